// libFuzzer target: the laboratory curves of `campaign --measured` (campaign::parse_measured, on
// the CSV layer of common/csv_table.hpp) must be accepted or refused with an InputError that names
// a line; any other exception, a crash or a sanitizer report is a finding. What is accepted must
// keep the reader's promises, and the comparison with a simulated series must stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/common/input_error.hpp"

namespace {

// A simulated series to compare with: 0 to 2 % axial strain, a peak at 0.5 %.
std::vector<bondlab::dem::SeriesRow> simulated() {
  std::vector<bondlab::dem::SeriesRow> series(21);
  for (std::size_t k = 0; k < series.size(); ++k) {
    auto& row = series[k];
    row.axial_strain = 0.001 * static_cast<double>(k);
    row.q = 1e5 * row.axial_strain / (0.005 + row.axial_strain);
    row.volumetric_strain = -0.1 * row.axial_strain + 0.5 * row.axial_strain * row.axial_strain;
  }
  return series;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto curves = bondlab::campaign::parse_measured(text, "fuzz.csv");
    if (curves.empty()) __builtin_trap();
    static const auto series = simulated();
    for (const auto& curve : curves) {
      if (!(curve.sigma3 > 0.0 && curve.sigma3 <= 1e9)) __builtin_trap();
      if (curve.q.empty() || curve.q.size() != curve.axial_strain.size() ||
          curve.q.size() != curve.volumetric_strain.size())
        __builtin_trap();
      for (std::size_t k = 0; k < curve.q.size(); ++k) {
        const double e = curve.axial_strain[k], v = curve.volumetric_strain[k];
        if (!(e >= 0.0 && e < 1.0) || !(v > -1.0 && v < 1.0) || !(std::fabs(curve.q[k]) <= 1e9))
          __builtin_trap();
        if (k > 0 && e < curve.axial_strain[k - 1]) __builtin_trap();
      }
      for (const auto& segment : bondlab::campaign::compare_with_measured(curve, series, 0.005)) {
        if (segment.points > 0 &&
            !(std::isfinite(segment.rmse_q) && std::isfinite(segment.rmse_volumetric_strain)))
          __builtin_trap();
      }
    }
  } catch (const bondlab::InputError& error) {
    if (error.where().file != "fuzz.csv" || error.where().line == 0) __builtin_trap();
  }
  return 0;
}
