#pragma once
// Stopping a long run cleanly on SIGTERM, SIGINT and SIGHUP: what a batch system sends at a time
// limit or a preemption, Ctrl-C, a closed terminal. The handler only records the signal. The long
// loops (biaxial steps, preparation stages, campaign runs, bootstrap replicates) poll it at their
// step boundaries, write their checkpoint and throw Interrupted; the command line turns that into
// exit code 3 ("interrupted, resumable") with the step reached and the command that resumes.
// A second signal ends the process at once, with exit code 3: checkpoints are written to a
// temporary file and renamed, so the one written before stays valid.

#include <functional>
#include <stdexcept>
#include <string>

namespace bondlab {

// The exit code of an interrupted, resumable command (README, "Exit codes").
inline constexpr int kExitInterrupted = 3;

// Installs the handlers of SIGTERM, SIGINT and SIGHUP (once, at the start of main).
void install_interrupt_handlers();

// Whether a signal asked this process to stop, and which (0 while none did).
[[nodiscard]] bool interrupt_requested() noexcept;
[[nodiscard]] int interrupt_signal() noexcept;
// Records `signal` as if it had arrived: another MPI rank's stop message, tests.
void request_interrupt(int signal) noexcept;
// Forgets a stop that was requested, so that the next long call runs: for a library embedding
// bondlab that requested the stop itself and goes on after it (the Python module, whose progress
// callable raised). A command never calls it: it ends after a stop.
void clear_interrupt() noexcept;

// "SIGTERM", "SIGINT", "SIGHUP", else "signal N".
[[nodiscard]] std::string signal_name(int signal);

// How an interrupted command goes on: the same command with --resume, or the same command again
// (it keeps no checkpoint, and starts over).
enum class Continuation { resume_flag, rerun };

// Thrown where a long loop stopped for a signal (after its checkpoint was written). `where` says
// where it stopped and what was kept, e.g. "at step 1200 (t = 0.0031 s); checkpoint DIR/checkpoint.h5
// written"; signal 0 is a stop that no signal asked for (a lost MPI rank).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, std::string where, Continuation continuation);
  [[nodiscard]] int signal() const noexcept { return signal_; }
  [[nodiscard]] const std::string& where() const noexcept { return where_; }
  [[nodiscard]] Continuation continuation() const noexcept { return continuation_; }
  // The line for the user, "PREFIX: interrupted by SIGTERM WHERE; resume with: COMMAND --resume".
  [[nodiscard]] std::string message(const std::string& prefix) const;
  // Prints message(prefix) on stderr, once: where a process must say it before it ends in a way
  // that leaves no time for the usual report (an MPI rank that aborts the job).
  void announce(const std::string& prefix) const;
  [[nodiscard]] bool announced() const noexcept { return announced_; }

 private:
  int signal_;
  std::string where_;
  Continuation continuation_;
  mutable bool announced_ = false;
};

// Throws Interrupted when a signal came; `where` is asked only then.
void throw_if_interrupted(const std::function<std::string()>& where, Continuation continuation);

}  // namespace bondlab
