#include "bondlab/dem/biaxial_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "bondlab/dem/analysis.hpp"

namespace bondlab::dem {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}
}  // namespace

std::vector<double> smoothed_q(const std::vector<SeriesRow>& series, double window) {
  std::vector<double> out(series.size(), 0.0);
  const double half = 0.5 * window;
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const double centre = series[k].axial_strain;
    while (hi < series.size() && series[hi].axial_strain <= centre + half) sum += series[hi++].q;
    while (series[lo].axial_strain < centre - half) sum -= series[lo++].q;
    out[k] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

BiaxialSummary summarize(const BiaxialResult& result, double max_inertial_number,
                         double max_unbalanced_force_ratio) {
  BiaxialSummary s;
  const auto& series = result.series;
  s.bonds_formed = result.info.bonds_formed;
  s.inertial_number_nominal = result.info.inertial_number;
  if (series.empty()) return s;
  const auto& last = series.back();
  s.max_axial_strain = last.axial_strain;

  // Peak, residual, volumetric extremes and bonds as every analysis of a series computes them.
  const auto scalars = analyse_series(series, kResidualWindow);
  s.peak_q = scalars.peak_q;
  s.axial_strain_at_peak = scalars.axial_strain_at_peak;
  s.p_at_peak = scalars.p_at_peak;
  s.sigma1_at_peak = scalars.p_at_peak + scalars.peak_q;  // σ1 = p + q of the smoothed peak
  s.residual_q = scalars.residual_q;
  s.min_volumetric_strain = scalars.min_volumetric_strain;
  s.axial_strain_at_min_volumetric = scalars.axial_strain_at_min_volumetric;
  s.final_volumetric_strain = scalars.final_volumetric_strain;
  s.bonds_broken_fraction = scalars.bonds_broken_fraction;
  s.bonds_broken_tension = last.bonds_broken_tension;
  s.bonds_broken_shear = last.bonds_broken_shear;
  s.bonds_crushed = last.bonds_crushed;

  // Distinct peak: the smoothed curve softens by more than kDistinctDrop after it.
  const auto smooth = smoothed_q(series, kPeakWindow);
  std::size_t raw = 0;
  double lowest_after_peak = s.peak_q;
  for (std::size_t k = 0; k < series.size(); ++k) {
    if (series[k].q > series[raw].q) raw = k;
    if (series[k].axial_strain >= s.axial_strain_at_peak)
      lowest_after_peak = std::min(lowest_after_peak, smooth[k]);
    s.max_volumetric_strain = std::max(s.max_volumetric_strain, series[k].volumetric_strain);
  }
  s.raw_peak_q = series[raw].q;
  s.axial_strain_at_raw_peak = series[raw].axial_strain;
  s.peak_is_distinct = s.peak_q > 0.0 && lowest_after_peak < (1.0 - kDistinctDrop) * s.peak_q;
  // The largest rise of ε_v above its lowest value so far (a sample that dilates after an initial
  // contraction and contracts again at large strain keeps the dilation it showed).
  double lowest_so_far = series.front().volumetric_strain;
  for (const auto& row : series) {
    lowest_so_far = std::min(lowest_so_far, row.volumetric_strain);
    s.max_dilation = std::max(s.max_dilation, row.volumetric_strain - lowest_so_far);
  }

  // Quasi-static state and the servo, over the records after the transition.
  std::vector<double> inertial, unbalanced, fluctuation;
  double error_sum = 0.0;
  for (const auto& row : series) {
    if (row.axial_strain < kSettleStrain) continue;
    inertial.push_back(row.inertial_number);
    unbalanced.push_back(row.unbalanced_force_ratio);
    fluctuation.push_back(row.fluctuation_ratio);
    s.inertial_number_max = std::max(s.inertial_number_max, row.inertial_number);
    s.sigma3_error_max = std::max(s.sigma3_error_max, std::fabs(row.sigma3_error));
    error_sum += std::fabs(row.sigma3_error);
  }
  s.sigma3_error_mean = inertial.empty() ? 0.0 : error_sum / static_cast<double>(inertial.size());
  s.inertial_number_median = median(inertial);
  s.unbalanced_force_ratio_median = median(unbalanced);
  s.fluctuation_ratio_median = median(fluctuation);
  if (s.inertial_number_median > max_inertial_number) {
    s.quasi_static_violations.push_back(
        fmt::format("median measured inertial number {:.3g} exceeds biaxial.max_inertial_number {:.3g}",
                    s.inertial_number_median, max_inertial_number));
  }
  if (s.unbalanced_force_ratio_median > max_unbalanced_force_ratio) {
    s.quasi_static_violations.push_back(
        fmt::format("median unbalanced-force ratio {:.3g} exceeds biaxial.max_unbalanced_force_ratio {:.3g}",
                    s.unbalanced_force_ratio_median, max_unbalanced_force_ratio));
  }
  s.quasi_static = s.quasi_static_violations.empty();
  return s;
}

}  // namespace bondlab::dem
