#include "bondlab/common/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

#include "bondlab/common/output_set.hpp"

namespace bondlab {
namespace {
std::filesystem::path temporary_name_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  auto name = target;
  name += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return name;
}

// Temporaries left by killed runs are removed the first time this process writes into a directory
// (not on every file: a checkpointing run writes the same file many times).
void clean_once(const std::filesystem::path& directory) {
  static std::mutex mutex;
  static std::set<std::filesystem::path> cleaned;
  const std::lock_guard lock(mutex);
  if (cleaned.insert(directory).second) remove_stale_temporaries(directory);
}

// A file's data reach the disk before it is renamed over the target: otherwise a crash or a full
// disk reported late (network file systems report it at fsync or close) could leave a target that
// is complete by name and short or empty in content.
void sync_to_disk(const std::filesystem::path& path, const std::filesystem::path& target) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) {
    const int cause = errno;
    throw std::runtime_error("write error on " + target.string() + ": " + std::strerror(cause));
  }
  const int synced = ::fsync(fd);
  const int cause = errno;
  ::close(fd);
  // EINVAL: the file system does not support fsync (pipes, some FUSE mounts): nothing to wait for.
  if (synced != 0 && cause != EINVAL) {
    throw std::runtime_error("write error on " + target.string() + ": " + std::strerror(cause));
  }
}
}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name_for(target_)) {
  if (target_.has_parent_path()) std::filesystem::create_directories(target_.parent_path());
  clean_once(target_.has_parent_path() ? target_.parent_path() : std::filesystem::path("."));
}

AtomicOutputFile::~AtomicOutputFile() {
  if (committed_) return;
  if (stream_.is_open()) stream_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

std::ofstream& AtomicOutputFile::stream() {
  if (!stream_.is_open()) {
    stream_.open(temporary_, std::ios::out | std::ios::trunc | std::ios::binary);
    if (!stream_) {
      const int cause = errno;
      throw std::runtime_error("cannot write " + temporary_.string() + ": " + std::strerror(cause));
    }
  }
  return stream_;
}

void AtomicOutputFile::commit() {
  if (stream_.is_open()) {
    stream_.flush();
    if (!stream_) throw std::runtime_error("write error on " + target_.string() + " (disk full?)");
    stream_.close();
    if (stream_.fail()) throw std::runtime_error("write error on " + target_.string() + " (disk full?)");
  }
  sync_to_disk(temporary_, target_);
  std::error_code error;
  std::filesystem::rename(temporary_, target_, error);
  if (error) throw std::runtime_error("cannot create " + target_.string() + ": " + error.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(std::ostream&)>& writer) {
  AtomicOutputFile file(target);
  writer(file.stream());
  file.commit();
}

}  // namespace bondlab
