#pragma once
// The file a fuzz target writes each input to before handing it to a reader that takes a path: one
// per process (the name carries the pid), removed when the process ends, so that fuzz runs leave
// nothing in the temporary directory.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace bondlab::fuzz {

class ScratchFile {
 public:
  ScratchFile(const std::string& stem, const std::string& extension)
      : path_(std::filesystem::temp_directory_path() /
              (stem + "." + std::to_string(::getpid()) + extension)) {}
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace bondlab::fuzz
