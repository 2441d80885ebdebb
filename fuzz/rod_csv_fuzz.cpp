// libFuzzer target: the rod CSV loader must accept a file or refuse it with an InputError; any
// other exception, a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/common/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto dataset = bondlab::calibration::parse_rod_csv(text, "fuzz.csv");
    // What was accepted must satisfy the loader's promises.
    for (const auto& test : dataset.tests) {
      if (test.size() < bondlab::calibration::kMinimumSamples) __builtin_trap();
      if (test.curve.displacement.size() != test.curve.force.size()) __builtin_trap();
    }
  } catch (const bondlab::InputError&) {
  }
  return 0;
}
