#pragma once
// Output files appear whole or not at all: content goes to a temporary file next to the target,
// which is renamed over the target only when it was written completely. A crash, an exception or
// a full disk leaves the previous file (or no file) behind, never a half-written one.

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace bondlab {

class AtomicOutputFile {
 public:
  explicit AtomicOutputFile(std::filesystem::path target);
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  ~AtomicOutputFile();  // removes the temporary file unless commit() succeeded

  // Path of the temporary file, for writers that open files themselves (HDF5).
  [[nodiscard]] const std::filesystem::path& temporary_path() const noexcept { return temporary_; }
  [[nodiscard]] const std::filesystem::path& target_path() const noexcept { return target_; }
  // Stream on the temporary file (opened on first use).
  std::ofstream& stream();
  // Flushes, checks for write errors and renames onto the target. Throws std::runtime_error.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

// Convenience: writes via `writer` and commits.
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(std::ostream&)>& writer);

}  // namespace bondlab
