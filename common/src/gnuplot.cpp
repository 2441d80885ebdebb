#include "bondlab/common/gnuplot.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <system_error>

#include "bondlab/common/output_set.hpp"

namespace bondlab {

std::string gnuplot_quote(const std::filesystem::path& path) {
  std::string out = "'";
  for (const char c : path.string()) {
    if (c == '\'')
      out += "''";
    else
      out += c;
  }
  return out + "'";
}

bool render_png(const std::filesystem::path& png, const std::string& script, int width, int height) {
  // A directory that holds only plots (a campaign's figures/) is written by nothing else that would
  // remove the temporaries a killed process left there.
  remove_stale_temporaries(png.parent_path());
  const std::string stem = png.string() + ".tmp." + std::to_string(::getpid());
  const std::filesystem::path script_path = stem + ".gp";
  const std::filesystem::path image_path = stem + ".png";
  {
    std::ofstream out(script_path);
    out << "set terminal pngcairo size " << width << "," << height << " enhanced font 'Sans,11'\n"
        << "set output " << gnuplot_quote(image_path) << "\n"
        << "set datafile separator ','\n"
        << script << "\nset output\n";
  }
  const std::string command = "gnuplot " + gnuplot_quote(script_path) + " 2>" + gnuplot_quote(stem + ".log");
  const int status = std::system(command.c_str());
  std::error_code ignored;
  bool ok = status == 0 && std::filesystem::exists(image_path);
  if (ok) {
    std::filesystem::rename(image_path, png, ignored);
    ok = !ignored;
  }
  if (!ok) {
    std::ifstream log(stem + ".log");
    std::string first_line;
    std::getline(log, first_line);
    std::cerr << "bondlab: warning: could not draw " << png.string()
              << (first_line.empty() ? " (is gnuplot installed?)" : ": " + first_line) << "\n";
  }
  std::filesystem::remove(script_path, ignored);
  std::filesystem::remove(image_path, ignored);
  std::filesystem::remove(stem + ".log", ignored);
  return ok;
}

}  // namespace bondlab
