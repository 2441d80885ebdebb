#pragma once
// One writer per output directory. A command that writes into DIR holds DIR/.bondlab-lock for as
// long as it runs: an flock(2) on the file (released by the kernel when the process ends, however
// it ends) and, in the file, who holds it (pid, host, start time, command line). A second writer is
// refused with InputError (exit code 2) naming the holder. A lock file whose holder ended without
// removing it (killed) is not locked any more: the next writer takes it over and says so.
//
// Campaigns: the whole campaign holds its DIR exclusively and each run's directory while it runs;
// `campaign --only` tasks of a job array hold the campaign DIR shared and their own run exclusively,
// so that distinct runs go on in parallel while the same run twice, or a whole campaign beside
// them, is refused.
//
// On a network file system the lock is as good as its flock(2): NFS (v4, and v3 with lockd) carries
// it between hosts; file systems whose locks are local to a node (Lustre mounted with localflock)
// protect only against writers on the same node.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bondlab {

inline constexpr const char* kLockName = ".bondlab-lock";

// Who holds (or last held) a lock, from its file.
struct LockHolder {
  long pid = 0;
  std::string host, started, command;
  [[nodiscard]] std::string describe() const;  // "pid 123 on host h, since 2026-..., `bondlab ...`"
};

class OutputLock {
 public:
  enum class Mode { exclusive, shared };
  // Takes the lock of `directory` (created when missing, and removed again on release when it is
  // still empty). Throws InputError naming `what` (the option, e.g. "--out") and the holder when
  // another process holds it; reports on stderr a stale lock it takes over.
  explicit OutputLock(std::filesystem::path directory, std::string what = "--out",
                      Mode mode = Mode::exclusive);
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();  // removes the lock file (and the directories it created, when still empty)

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  std::vector<std::filesystem::path> created_;  // directories this lock created, outermost first
  Mode mode_;
  int fd_ = -1;
};

// The holder named in DIR/.bondlab-lock, if the file is there and names one.
[[nodiscard]] std::optional<LockHolder> read_lock_holder(const std::filesystem::path& directory);

}  // namespace bondlab
