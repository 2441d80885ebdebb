#pragma once
// A file shared by two output directories without a second copy on disk: results that are read,
// never written again (a prepared sample, a finished run's files).

#include <filesystem>

namespace bondlab {

// Makes `to` (which must not exist) a hard link to `from`, or a copy of it where the file system
// has no hard links between the two places (another device, no link support). Throws
// std::filesystem::filesystem_error when neither works.
void link_or_copy_file(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace bondlab
