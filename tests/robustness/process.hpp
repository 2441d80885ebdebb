#pragma once
// Processes for the reliability tests: bondlab started in the background (to be signalled, or to
// hold a lock while another writer tries), waited for with a deadline, and files waited for.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "../support/run_logged.hpp"

namespace bondlab::testing {

// A shell command running in the background with stdout and stderr into `log`.
class Background {
 public:
  Background(const std::string& command_line, std::filesystem::path log) : log_(std::move(log)) {
    const std::string command = "exec env " + command_line + " >" + log_.string() + " 2>&1";
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() {
    if (pid_ > 0 && !finished_) {
      ::kill(pid_, SIGKILL);
      (void)wait();
    }
  }
  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int number) const { ::kill(pid_, number); }
  // Waits for the end: the exit code, or 128 + the signal; -1 when it did not end in `limit`.
  int wait(std::chrono::seconds limit = std::chrono::seconds(120)) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    finished_ = true;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
  }
  [[nodiscard]] std::string output() const { return read_file(log_); }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  bool finished_ = false;
};

// Waits until `ready` holds (polling), at most `limit`; whether it did.
template <class Ready>
bool wait_until(Ready ready, std::chrono::milliseconds limit = std::chrono::milliseconds(60000)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace bondlab::testing
