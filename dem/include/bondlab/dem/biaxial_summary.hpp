#pragma once
// The figures a drained biaxial test is reported by, computed from its time series. Definitions
// (also written next to every value in summary.json):
//   q = (σ1 − σ3)/2 and p = (σ1 + σ3)/2, as in the paper's Section 3.3 (half the deviator).
//   peak q          — the largest q of the curve smoothed by a centred moving average over
//                     kPeakWindow of axial strain (the raw curve of a few thousand discs carries
//                     spikes of a few percent at every rearrangement); the raw maximum is kept too.
//   peak_is_distinct — the smoothed curve falls after its peak by more than kDistinctDrop of the
//                     peak before the end of the test: a softening curve. An unbonded, hardening
//                     curve has no distinct peak; its "peak" is then only the highest smoothed q.
//   residual q      — mean q over the last kResidualWindow of axial strain.
//   ε_v             — (A − A0)/A0 of the walls' box, dilation positive; the maximum dilation is
//                     the largest rise of ε_v above its lowest value before that point.
//   measured I      — γ̇·d50·√(ρ/p) with γ̇ = ε̇_1 − ε̇_3 measured from the walls over each record
//                     interval; its median and maximum over the records after kSettleStrain.
//   quasi-static    — median measured I <= biaxial.max_inertial_number and median unbalanced-force
//                     ratio <= biaxial.max_unbalanced_force_ratio, over the records after
//                     kSettleStrain (the first records are the transition from rest to the rate).
//   σ3 error        — |σ3 − target|/target of the records after kSettleStrain of axial strain.

#include <cstdint>
#include <string>
#include <vector>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::dem {

inline constexpr double kPeakWindow = 2.5e-3;    // axial strain
inline constexpr double kDistinctDrop = 0.05;    // of the peak
inline constexpr double kResidualWindow = 0.02;  // axial strain
inline constexpr double kSettleStrain = 5.0e-3;  // axial strain

struct BiaxialSummary {
  double peak_q = 0, axial_strain_at_peak = 0, sigma1_at_peak = 0, p_at_peak = 0;
  double raw_peak_q = 0, axial_strain_at_raw_peak = 0;
  bool peak_is_distinct = false;
  double residual_q = 0;
  double min_volumetric_strain = 0, axial_strain_at_min_volumetric = 0;
  double max_volumetric_strain = 0, final_volumetric_strain = 0, max_dilation = 0;
  std::int64_t bonds_formed = 0, bonds_broken_tension = 0, bonds_broken_shear = 0, bonds_crushed = 0;
  double bonds_broken_fraction = 0;
  double inertial_number_nominal = 0, inertial_number_median = 0, inertial_number_max = 0;
  double unbalanced_force_ratio_median = 0, fluctuation_ratio_median = 0;
  bool quasi_static = true;
  std::vector<std::string> quasi_static_violations;  // sentences, empty when quasi-static
  double sigma3_error_max = 0, sigma3_error_mean = 0;
  double max_axial_strain = 0;
};

// `max_inertial_number` and `max_unbalanced_force_ratio` are the quasi-static limits.
[[nodiscard]] BiaxialSummary summarize(const BiaxialResult& result, double max_inertial_number,
                                       double max_unbalanced_force_ratio);

// q of the series smoothed by a centred moving average over `window` of axial strain.
[[nodiscard]] std::vector<double> smoothed_q(const std::vector<SeriesRow>& series, double window);

}  // namespace bondlab::dem
