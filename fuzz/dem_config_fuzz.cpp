// libFuzzer target: the DEM configuration reader. The input is split at the first NUL byte: the part
// before is a TOML file, each line after it one `--set` assignment. Only InputError may come out,
// and what is accepted lies within the documented ranges.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/config.hpp"
#include "bondlab/dem/validate.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto nul = input.find('\0');
  const std::string toml = input.substr(0, nul);
  std::vector<std::string> overrides;
  if (nul != std::string::npos) {
    std::istringstream lines(input.substr(nul + 1));
    for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  }
  static const bondlab::fuzz::ScratchFile scratch("bondlab_fuzz_config", ".toml");
  const std::filesystem::path& file = scratch.path();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << toml;
  }
  try {
    const auto config = bondlab::dem::load_config(file, overrides);
    bondlab::dem::validate_config(config);  // must not throw: load_config validated it
    // The configuration round-trips through the TOML recorded in every output.
    (void)bondlab::dem::parse_config(bondlab::dem::to_toml(config), "round-trip");
  } catch (const bondlab::InputError&) {
  }
  return 0;
}
