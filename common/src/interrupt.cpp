#include "bondlab/common/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>

#include "bondlab/common/command_line.hpp"

namespace bondlab {
namespace {

std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

// Only async-signal-safe calls here: write(2) of fixed texts and _exit.
void say(const char* text) noexcept {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

const char* notice_of(int signal) noexcept {
  switch (signal) {
    case SIGTERM:
      return "\nbondlab: SIGTERM received: stopping at the next step boundary (a second signal ends at "
             "once)\n";
    case SIGINT:
      return "\nbondlab: SIGINT received: stopping at the next step boundary (a second signal ends at "
             "once)\n";
    case SIGHUP:
      return "\nbondlab: SIGHUP received: stopping at the next step boundary (a second signal ends at "
             "once)\n";
    default: return "\nbondlab: signal received: stopping at the next step boundary\n";
  }
}

extern "C" void on_stop_signal(int signal) {
  int none = 0;
  if (received.compare_exchange_strong(none, signal)) {
    say(notice_of(signal));
    return;
  }
  // A second signal: the user (or the batch system) will not wait. The last checkpoint on disk is
  // whole (written to a temporary and renamed); temporaries of this process are removed by the
  // next run in the same directory.
  say("bondlab: second signal: ending now; the last checkpoint written is kept (exit code 3)\n");
  ::_exit(kExitInterrupted);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // the loops poll; system calls in flight go on
  for (const int signal : {SIGTERM, SIGINT, SIGHUP}) ::sigaction(signal, &action, nullptr);
}

bool interrupt_requested() noexcept { return received.load(std::memory_order_relaxed) != 0; }
int interrupt_signal() noexcept { return received.load(std::memory_order_relaxed); }

void request_interrupt(int signal) noexcept {
  int none = 0;
  received.compare_exchange_strong(none, signal);
}

void clear_interrupt() noexcept { received.store(0, std::memory_order_relaxed); }

std::string signal_name(int signal) {
  switch (signal) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    case SIGHUP: return "SIGHUP";
    default: return "signal " + std::to_string(signal);
  }
}

Interrupted::Interrupted(int signal, std::string where, Continuation continuation)
    : std::runtime_error("interrupted " + where),
      signal_(signal),
      where_(std::move(where)),
      continuation_(continuation) {}

std::string Interrupted::message(const std::string& prefix) const {
  const bool resume = continuation_ == Continuation::resume_flag;
  return prefix + ": interrupted" + (signal_ != 0 ? " by " + signal_name(signal_) : std::string()) + " " +
         where_ + "; " + (resume ? "resume with: " : "start it again with: ") +
         command_line(resume ? "--resume" : "");
}

void Interrupted::announce(const std::string& prefix) const {
  if (announced_) return;
  std::cerr << message(prefix) << std::endl;
  announced_ = true;
}

void throw_if_interrupted(const std::function<std::string()>& where, Continuation continuation) {
  if (interrupt_requested()) throw Interrupted(interrupt_signal(), where(), continuation);
}

}  // namespace bondlab
