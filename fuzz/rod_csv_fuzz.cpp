// libFuzzer target: the rod CSV loader (calibration::parse_rod_csv on the CSV layer of
// common/csv_table.hpp, fast-cpp-csv-parser underneath) must accept a file or refuse it with an
// InputError that names a line; any other exception, a crash or a sanitizer report is a finding.
#include <cmath>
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
      const auto& curve = test.curve;
      if (test.size() < bondlab::calibration::kMinimumSamples) __builtin_trap();
      if (curve.displacement.size() != curve.force.size() || test.lines.size() != curve.force.size())
        __builtin_trap();
      for (std::size_t k = 0; k < curve.force.size(); ++k) {
        if (!std::isfinite(curve.force[k]) || !std::isfinite(curve.displacement[k])) __builtin_trap();
        if (curve.displacement[k] < 0.0 || (k > 0 && curve.displacement[k] < curve.displacement[k - 1]))
          __builtin_trap();
        if (k > 0 && test.lines[k] <= test.lines[k - 1]) __builtin_trap();
      }
      // A rotation test's view holds its whole path, finite, sample for sample.
      if (test.is_rotation_test()) {
        const auto& r = test.rotation;
        for (const auto* v : {&r.slip, &r.rotation, &r.shear_force, &r.moment}) {
          if (v->size() != curve.force.size()) __builtin_trap();
          for (const double x : *v) {
            if (!std::isfinite(x)) __builtin_trap();
          }
        }
      }
    }
  } catch (const bondlab::InputError& error) {
    if (error.where().file != "fuzz.csv" || error.where().line == 0) __builtin_trap();
  }
  return 0;
}
