#pragma once
// TOML files must be UTF-8, and the TOML parser bondlab uses (toml11 3.7) reads past the end of its
// buffer on some invalid sequences (a multi-byte lead byte at the end of a literal string): text is
// checked here before it is parsed.

#include <cstddef>
#include <optional>
#include <string_view>

namespace bondlab {

struct TextPosition {
  std::size_t line = 1;    // 1-based
  std::size_t column = 1;  // 1-based, in characters
};

// Where the first byte that is not part of a well-formed UTF-8 sequence lies (overlong forms,
// surrogates and code points above U+10FFFF are ill-formed too), or nullopt when all is UTF-8.
[[nodiscard]] std::optional<TextPosition> first_invalid_utf8(std::string_view text) noexcept;

}  // namespace bondlab
