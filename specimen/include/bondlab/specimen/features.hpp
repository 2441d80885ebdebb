#pragma once
// The features of one drained triaxial curve (q and ε_v against ε_a), by which a diagnosis says
// where a model misses measured curves:
//   initial stiffness   dq/dε_a fitted by least squares through the points up to 30 % of the peak q
//                       (at least the first two points after the start) [Pa]
//   peak q, ε_a at it   the largest q and its axial strain
//   softening           the peak q less the residual q [Pa] (0 when the peak lies in the residual
//                       window: a hardening curve)
//   residual q          the mean q over the last `residual_window` of axial strain
//   dilation rate       dε_v/dε_a fitted by least squares over the peak segment 0.8..1.2 ε_p (at
//                       least the three points nearest the peak) [−]
//   maximum dilation    the largest ε_v (dilation > 0)
//   final ε_v           the last ε_v
// Measured and simulated curves are read alike, so the same rule applies to both.

#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/dem/biaxial.hpp"

namespace bondlab::specimen {

enum class Feature : std::size_t {
  initial_stiffness,
  peak_q,
  peak_strain,
  softening,
  residual_q,
  dilation_rate,
  max_dilation,
  final_volumetric,
};
inline constexpr std::size_t kFeatureCount = 8;
[[nodiscard]] std::string_view to_string(Feature feature);
// The SI unit of a feature ("Pa" or "" for strains and rates).
[[nodiscard]] std::string_view feature_unit(Feature feature);

using CurveFeatures = std::array<double, kFeatureCount>;

// The features of a curve given as columns (axial strain increasing; at least 3 points).
[[nodiscard]] CurveFeatures curve_features(const std::vector<double>& axial_strain,
                                           const std::vector<double>& q,
                                           const std::vector<double>& volumetric_strain,
                                           double residual_window);
[[nodiscard]] CurveFeatures curve_features(const campaign::MeasuredCurve& curve, double residual_window);
[[nodiscard]] CurveFeatures curve_features(const std::vector<dem::SeriesRow>& series, double residual_window);

// A feature measured against the model's replicates at one σ3.
struct FeatureComparison {
  Feature feature = Feature::peak_q;
  double measured = 0.0;
  double model_mean = 0.0, model_sd = 0.0;  // over the replicate samples
  double z = 0.0;        // (measured − mean) / (sd √(1 + 1/R)); NaN without replicate scatter
  bool flagged = false;  // |z| > 2: beyond the scatter between specimens
};

// Every feature of the measured curve against those of the replicate series (R ≥ 1).
[[nodiscard]] std::vector<FeatureComparison> compare_features(
    const campaign::MeasuredCurve& measured, const std::vector<std::vector<dem::SeriesRow>>& replicates,
    double residual_window);

}  // namespace bondlab::specimen
