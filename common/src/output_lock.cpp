#include "bondlab/common/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <sstream>

#include "bondlab/common/command_line.hpp"
#include "bondlab/common/input_error.hpp"

namespace bondlab {
namespace {

namespace fs = std::filesystem;

std::string this_host() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "unknown";
  return name.data();
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text.data();
}

std::string read_all(int fd) {
  std::string text;
  std::array<char, 4096> buffer{};
  for (off_t offset = 0;;) {
    const ssize_t got = ::pread(fd, buffer.data(), buffer.size(), offset);
    if (got <= 0) break;
    text.append(buffer.data(), static_cast<std::size_t>(got));
    offset += got;
    if (text.size() > 65536) break;  // not a lock file of ours
  }
  return text;
}

// "pid=..", "host=..", "started=..", "command=.." lines; nullopt without a pid.
std::optional<LockHolder> parse_holder(const std::string& text) {
  LockHolder holder;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const auto equals = line.find('=');
    if (equals == std::string::npos) continue;
    const std::string key = line.substr(0, equals), value = line.substr(equals + 1);
    if (key == "pid")
      holder.pid = std::strtol(value.c_str(), nullptr, 10);
    else if (key == "host")
      holder.host = value;
    else if (key == "started")
      holder.started = value;
    else if (key == "command")
      holder.command = value;
  }
  if (holder.pid <= 0) return std::nullopt;
  return holder;
}

std::string format_holder(const LockHolder& holder) {
  return "pid=" + std::to_string(holder.pid) + "\nhost=" + holder.host + "\nstarted=" + holder.started +
         "\ncommand=" + holder.command + "\n";
}

bool write_all(int fd, const std::string& text) {
  if (::ftruncate(fd, 0) != 0) return false;
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t put = ::pwrite(fd, text.data() + done, text.size() - done, static_cast<off_t>(done));
    if (put <= 0) return false;
    done += static_cast<std::size_t>(put);
  }
  return true;
}

// The file locked through `fd` is still the one at `path`: a holder that releases removes the file
// before it unlocks, so a lock taken on the removed file protects nothing.
bool still_at_path(int fd, const fs::path& path) {
  struct stat opened {
  }, named{};
  return ::fstat(fd, &opened) == 0 && ::stat(path.c_str(), &named) == 0 && opened.st_ino == named.st_ino &&
         opened.st_dev == named.st_dev;
}

// The directories that creating `directory` would make, outermost first.
std::vector<fs::path> missing_directories(const fs::path& directory) {
  std::vector<fs::path> missing;
  std::error_code error;
  for (fs::path p = fs::absolute(directory, error); !p.empty() && !fs::exists(p, error);
       p = p.parent_path()) {
    missing.insert(missing.begin(), p);
    if (p == p.root_path()) break;
  }
  return missing;
}

}  // namespace

std::string LockHolder::describe() const {
  std::string text = "pid " + std::to_string(pid) + " on host " + host;
  if (!started.empty()) text += ", since " + started;
  if (!command.empty()) text += ": " + command;
  return text;
}

std::optional<LockHolder> read_lock_holder(const fs::path& directory) {
  const int fd = ::open((directory / kLockName).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  const auto holder = parse_holder(read_all(fd));
  ::close(fd);
  return holder;
}

OutputLock::OutputLock(fs::path directory, std::string what, Mode mode) : mode_(mode) {
  if (directory.empty()) directory = ".";
  created_ = missing_directories(directory);
  std::error_code error;
  fs::create_directories(directory, error);
  if (error)
    throw InputError({what, 0, 0}, "cannot create directory " + directory.string() + ": " + error.message());
  path_ = directory / kLockName;
  for (int attempt = 0; fd_ < 0; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int cause = errno;
      throw InputError({what, 0, 0},
                       "cannot create the lock file " + path_.string() + ": " + std::strerror(cause));
    }
    if (::flock(fd, (mode == Mode::exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
      const int cause = errno;
      if (cause == EWOULDBLOCK) {
        const auto holder = parse_holder(read_all(fd));
        ::close(fd);
        throw InputError({what, 0, 0},
                         directory.string() + " is being written by another bondlab (" +
                             (holder ? holder->describe()
                                     : std::string("job-array tasks of this campaign, `campaign --only`")) +
                             "); wait until it ends, or write elsewhere");
      }
      // ENOLCK, EOPNOTSUPP, ENOSYS: the file system has no locks. Go on unprotected, and say so.
      std::cerr << "bondlab: WARNING: cannot lock " << path_.string() << " (" << std::strerror(cause)
                << "): another writer into " << directory.string() << " would not be detected\n";
    }
    if (still_at_path(fd, path_) || attempt >= 20) {
      fd_ = fd;
    } else {
      ::close(fd);
    }
  }
  if (const auto previous = parse_holder(read_all(fd_))) {
    // A lock file we could lock names a holder that ended without releasing it (killed).
    std::cerr << "bondlab: taking over the lock " << path_.string() << " left by " << previous->describe()
              << " (it no longer holds it)\n";
  }
  const LockHolder me{static_cast<long>(::getpid()), this_host(), utc_now(), command_line()};
  // Shared holders (job-array tasks) leave the file empty: the tasks are named by their runs' locks.
  if (!write_all(fd_, mode == Mode::exclusive ? format_holder(me) : std::string())) {
    const int cause = errno;
    ::unlink(path_.c_str());
    ::close(fd_);
    throw InputError({what, 0, 0},
                     "cannot write the lock file " + path_.string() + ": " + std::strerror(cause));
  }
}

OutputLock::~OutputLock() {
  // Shared: only the last holder removes the file (it alone gets the lock exclusively).
  const bool alone = mode_ == Mode::exclusive || ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
  if (alone && still_at_path(fd_, path_)) ::unlink(path_.c_str());
  ::close(fd_);
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
    std::error_code ignored;
    if (!fs::remove(*it, ignored)) break;  // not empty: the outputs are there
  }
}

}  // namespace bondlab
