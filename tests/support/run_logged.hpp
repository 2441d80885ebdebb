#pragma once
// Runs a shell command for end-to-end tests that need the exact exit status (a signal shows as
// 128 + its number, so "never a signal" can be asserted) and the output in a file of the test's
// own work directory. Every end-to-end test of the command line runs bondlab through these.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bondlab::testing {

struct Outcome {
  int status = -1;  // exit code, or 128 + signal
  std::string out;  // stdout + stderr
};

// The whole file, bytes as they are (empty when it cannot be read).
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `command_line` through the shell with stdout and stderr into `log`.
inline Outcome run_logged(const std::string& command_line, const std::filesystem::path& log) {
  const std::string command = command_line + " >" + log.string() + " 2>&1";
  const int raw = std::system(command.c_str());
  Outcome o;
  if (WIFEXITED(raw)) o.status = WEXITSTATUS(raw);
  if (WIFSIGNALED(raw)) o.status = 128 + WTERMSIG(raw);
  o.out = read_file(log);
  return o;
}

#ifdef BONDLAB_EXECUTABLE
// The bondlab under test with `arguments`, on one thread (figures that do not depend on the
// machine's cores), logged in `work` under this process's id.
inline Outcome run_bondlab(const std::string& arguments, const std::filesystem::path& work) {
  return run_logged(std::string("OMP_NUM_THREADS=1 ") + BONDLAB_EXECUTABLE + " " + arguments,
                    work / ("log." + std::to_string(::getpid())));
}

// A fresh, empty directory under the system temporary directory, removed by the destructor.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("bondlab_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

// The bondlab under test with `arguments`, logged in a scratch directory of its own.
inline Outcome run_bondlab(const std::string& arguments) {
  const ScratchDirectory log_directory("log");
  return run_bondlab(arguments, log_directory.path());
}
#endif

// Empties `directory` (creating it).
inline void reset_directory(const std::filesystem::path& directory) {
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
}

// A suite that owns an empty work directory from its first case to its last: CTest runs each case
// as its own process, several at once, so `Directory` is one per process (e.g. named by the pid).
template <const std::filesystem::path& Directory>
class WorkDirectorySuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { reset_directory(Directory); }
  static void TearDownTestSuite() {
    std::error_code ignored;
    std::filesystem::remove_all(Directory, ignored);
  }
};

}  // namespace bondlab::testing
