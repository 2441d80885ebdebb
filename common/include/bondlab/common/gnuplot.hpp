#pragma once
// PNG plots through gnuplot (Debian's gnuplot-nox). Plots are a convenience: when gnuplot is
// missing or fails, the caller gets `false` and a warning on stderr, never a failed run.

#include <filesystem>
#include <string>

namespace bondlab {

// Renders `script` (gnuplot commands after the terminal/output lines) into `png` atomically.
bool render_png(const std::filesystem::path& png, const std::string& script, int width = 1200,
                int height = 800);

// Quotes a path for a gnuplot string literal.
std::string gnuplot_quote(const std::filesystem::path& path);

}  // namespace bondlab
