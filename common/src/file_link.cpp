#include "bondlab/common/file_link.hpp"

#include <system_error>

namespace bondlab {

void link_or_copy_file(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code error;
  std::filesystem::create_hard_link(from, to, error);
  if (error) std::filesystem::copy_file(from, to);
}

}  // namespace bondlab
