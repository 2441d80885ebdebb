// libFuzzer target: the free parameters of `calibrate --triaxial --free KEY=LO:HI` and the hidden
// parameters of `synth --kind triaxial --set KEY=VALUE` (specimen/free_parameter.hpp), one
// specification per line of the input. Each must be accepted or refused with an InputError naming
// the option and its key; any other exception, a crash or a sanitizer report is a finding. What is
// accepted must be a finite interval, and its bounds, written as a campaign file's axis holds them
// (FreeParameter::toml_value), must read back to the same values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "bondlab/specimen/free_parameter.hpp"

namespace {

namespace sp = bondlab::specimen;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size() && lines.size() < 16) {
    const auto end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

// The value as the campaign file holds it, without TOML's quotes.
std::string unquoted(const std::string& toml) {
  return toml.size() >= 2 && toml.front() == '"' ? toml.substr(1, toml.size() - 2) : toml;
}

// A bound written for the campaign file reads back, through the --set reader, to the value set.
void check_round_trip(const sp::FreeParameter& p, double si) {
  const auto back = sp::parse_parameter_value(p.key + "=" + unquoted(p.toml_value(si)));
  if (back.key != p.key || back.low != p.settable(si)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto lines = lines_of(text);
  try {
    const auto parameters = sp::parse_free_parameters(lines);
    if (parameters.size() != lines.size()) __builtin_trap();
    for (std::size_t k = 0; k < parameters.size(); ++k) {
      const auto& p = parameters[k];
      if (p.key.empty() || !(std::isfinite(p.low) && std::isfinite(p.high) && p.low < p.high))
        __builtin_trap();
      for (std::size_t j = 0; j < k; ++j)
        if (parameters[j].key == p.key) __builtin_trap();
      check_round_trip(p, p.low);
      check_round_trip(p, p.high);
    }
  } catch (const bondlab::InputError& error) {
    if (!starts_with(error.message(), "--free")) __builtin_trap();
  }
  for (const auto& line : lines) {
    try {
      const auto p = sp::parse_parameter_value(line);
      if (p.low != p.high || !std::isfinite(p.low)) __builtin_trap();
    } catch (const bondlab::InputError& error) {
      if (!starts_with(error.message(), "--set")) __builtin_trap();
    }
  }
  return 0;
}
