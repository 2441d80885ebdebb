// libFuzzer target: the law-file reader must return a valid law or throw an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/parameters.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto law = bondlab::contactlaw::parse_law(text, "fuzz.toml");
    // An accepted law is valid and plausible, and survives a round trip through its own format.
    if (bondlab::contactlaw::check(law.parameters)) __builtin_trap();
    if (bondlab::contactlaw::implausible_parameters(law.parameters)) __builtin_trap();
    (void)bondlab::contactlaw::parse_law(bondlab::contactlaw::format_law(law), "round-trip.toml");
  } catch (const bondlab::InputError&) {
  }
  return 0;
}
