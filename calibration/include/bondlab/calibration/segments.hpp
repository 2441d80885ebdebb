#pragma once
// The branches of a measured curve, found from the data alone (no model): for tension and shear
// the pre-peak (elastic) branch, the peak, the post-peak branch and the residual plateau; for
// compression the elastic branch and what follows crushing. The fit uses them (stiffness from the
// elastic branch, strength from the peak, μ from the plateau) and the diagnosis reports errors per
// branch, under exactly these names.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {

// Half-open range of sample indices [begin, end).
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  [[nodiscard]] bool empty() const noexcept { return end <= begin; }
  [[nodiscard]] std::size_t size() const noexcept { return empty() ? 0 : end - begin; }
  [[nodiscard]] bool contains(std::size_t i) const noexcept { return i >= begin && i < end; }
};

struct Branch {
  contactlaw::CurveBranch kind = contactlaw::CurveBranch::pre_peak;
  IndexRange range;
  [[nodiscard]] std::string_view name() const { return contactlaw::to_string(kind); }
};

struct CurveSegments {
  contactlaw::TestType type = contactlaw::TestType::shear;
  // Tension and shear. pre_peak + peak + post_peak + residual cover the curve in order.
  IndexRange pre_peak, peak, post_peak, residual;
  // Compression. elastic + post_crush cover the curve; post_crush is empty when no crushing shows.
  IndexRange elastic, post_crush;

  // The sample carrying the strength: the last sample before the drop (tension, shear), the last
  // elastic sample (compression, when crushed), else the maximum.
  std::size_t peak_index = 0;
  bool has_peak = false;      // a failure is visible (tension/shear: a drop; compression: crushing)
  bool brittle = false;       // the force falls by more than half the drop within one sample
  bool has_residual = false;  // a residual plateau was found after the peak
  double noise = 0.0;         // the noise level the analysis used [N]

  // The non-empty branches in curve order, with their names.
  [[nodiscard]] std::vector<Branch> branches() const;
  // The branch sample i belongs to (none: between branches or beyond the curve).
  [[nodiscard]] std::optional<contactlaw::CurveBranch> branch_at(std::size_t i) const;
};

// Finds the branches. `noise` is the force noise [N] (estimate_noise); thresholds scale with it so
// that noise does not fake a peak or end the plateau early.
[[nodiscard]] CurveSegments analyse_curve(const contactlaw::RodCurve& curve, double noise);
// Estimates the noise itself.
[[nodiscard]] CurveSegments analyse_curve(const contactlaw::RodCurve& curve);

}  // namespace bondlab::calibration
