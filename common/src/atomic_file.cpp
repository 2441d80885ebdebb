#include "bondlab/common/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <stdexcept>
#include <system_error>

namespace bondlab {
namespace {
std::filesystem::path temporary_name_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  auto name = target;
  name += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return name;
}
}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name_for(target_)) {
  if (target_.has_parent_path()) std::filesystem::create_directories(target_.parent_path());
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
    if (!stream_) throw std::runtime_error("cannot write " + temporary_.string());
  }
  return stream_;
}

void AtomicOutputFile::commit() {
  if (stream_.is_open()) {
    stream_.flush();
    if (!stream_) throw std::runtime_error("write error on " + target_.string());
    stream_.close();
    if (stream_.fail()) throw std::runtime_error("write error on " + target_.string());
  }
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
