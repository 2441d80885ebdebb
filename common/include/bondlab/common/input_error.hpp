#pragma once
// Errors about user input (files, command-line values) that carry where the problem is.
// The message reads like a compiler diagnostic, "file:line:column: what was expected",
// so editors and users can jump straight to the offending cell.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace bondlab {

struct SourceLocation {
  std::string file;        // empty when the input is not a file (a command-line value)
  std::size_t line = 0;    // 1-based; 0 when unknown
  std::size_t column = 0;  // 1-based; 0 when unknown
};

// Thrown for malformed input. Applications map it to exit code 2.
class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation where, const std::string& message);
  explicit InputError(const std::string& message) : InputError(SourceLocation{}, message) {}

  [[nodiscard]] const SourceLocation& where() const noexcept { return where_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

}  // namespace bondlab
