#include "bondlab/common/input_error.hpp"

namespace bondlab {
namespace {
std::string format(const SourceLocation& where, const std::string& message) {
  std::string text;
  if (!where.file.empty()) {
    text.append(where.file);
    if (where.line > 0) {
      text.push_back(':');
      text.append(std::to_string(where.line));
      if (where.column > 0) {
        text.push_back(':');
        text.append(std::to_string(where.column));
      }
    }
    text.append(": ");
  }
  text.append(message);
  return text;
}
}  // namespace

InputError::InputError(SourceLocation where, const std::string& message)
    : std::runtime_error(format(where, message)), where_(std::move(where)), message_(message) {}

}  // namespace bondlab
