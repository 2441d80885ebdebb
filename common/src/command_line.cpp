#include "bondlab/common/command_line.hpp"

#include <algorithm>

namespace bondlab {
namespace {

std::vector<std::string>& recorded() {
  static std::vector<std::string> words;
  return words;
}

// Words made of these characters need no quotes in a POSIX shell.
bool plain(std::string_view word) {
  return !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           std::string_view("_-./=:,+@%").find(c) != std::string_view::npos;
  });
}

std::string quoted(std::string_view word) {
  if (plain(word)) return std::string(word);
  std::string out = "'";
  for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void record_command_line(int argc, const char* const* argv) {
  recorded().assign(argv, argv + std::max(argc, 0));
}

const std::vector<std::string>& command_words() { return recorded(); }

std::string shell_command_line(const std::vector<std::string>& words) {
  std::string line;
  for (const auto& word : words) line += (line.empty() ? "" : " ") + quoted(word);
  return line;
}

std::string command_line(std::string_view flag) {
  auto words = recorded();
  if (!flag.empty() && std::find(words.begin(), words.end(), flag) == words.end()) words.emplace_back(flag);
  return shell_command_line(words);
}

}  // namespace bondlab
