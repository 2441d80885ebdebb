#pragma once
// The command line this process was started with, as words and as a line a shell reads back: the
// lock of an output directory names it, and an interrupted command prints the line that resumes it.

#include <string>
#include <string_view>
#include <vector>

namespace bondlab {

// Records argv (once, at the start of main).
void record_command_line(int argc, const char* const* argv);

// The words recorded (empty when none were).
[[nodiscard]] const std::vector<std::string>& command_words();

// The words quoted for a POSIX shell, joined by spaces.
[[nodiscard]] std::string shell_command_line(const std::vector<std::string>& words);

// The recorded command line; with `flag`, that flag appended unless it is there already.
[[nodiscard]] std::string command_line(std::string_view flag = {});

}  // namespace bondlab
