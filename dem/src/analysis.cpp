#include "bondlab/dem/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "bondlab/dem/biaxial_summary.hpp"

namespace bondlab::dem {

SeriesScalars analyse_series(const std::vector<SeriesRow>& series, double residual_window) {
  if (series.empty()) throw std::invalid_argument("analyse_series: empty series");
  if (!(residual_window > 0.0))
    throw std::invalid_argument("analyse_series: residual window must be positive");
  SeriesScalars out;
  const auto& first = series.front();
  const auto& last = series.back();
  // The peak of the curve smoothed over kPeakWindow of axial strain (biaxial_summary.hpp): a raw
  // maximum of a few thousand discs is the highest of the spikes every rearrangement makes.
  const auto smooth = smoothed_q(series, kPeakWindow);
  std::size_t peak = 0;
  for (std::size_t k = 1; k < series.size(); ++k) {
    if (smooth[k] > smooth[peak]) peak = k;  // the first of equal maxima
  }
  out.peak_q = smooth[peak];
  out.axial_strain_at_peak = series[peak].axial_strain;
  out.p_at_peak = series[peak].p;
  out.min_volumetric_strain = first.volumetric_strain;
  out.axial_strain_at_min_volumetric = first.axial_strain;
  for (const auto& row : series) {
    if (row.volumetric_strain < out.min_volumetric_strain) {
      out.min_volumetric_strain = row.volumetric_strain;
      out.axial_strain_at_min_volumetric = row.axial_strain;
    }
  }
  out.final_volumetric_strain = last.volumetric_strain;
  out.final_axial_strain = last.axial_strain;
  // Residual: the rows within the last `residual_window` of axial strain (at least the last row).
  const double from = last.axial_strain - residual_window;
  double q_sum = 0.0, p_sum = 0.0;
  std::size_t count = 0;
  for (const auto& row : series) {
    if (row.axial_strain >= from) {
      q_sum += row.q;
      p_sum += row.p;
      ++count;
    }
  }
  out.residual_q = q_sum / static_cast<double>(count);
  out.residual_p = p_sum / static_cast<double>(count);
  out.bonds_formed = first.bonds_intact + first.bonds_broken_tension + first.bonds_broken_shear;
  out.bonds_broken = last.bonds_broken_tension + last.bonds_broken_shear;
  out.bonds_broken_fraction =
      out.bonds_formed > 0 ? static_cast<double>(out.bonds_broken) / static_cast<double>(out.bonds_formed)
                           : 0.0;
  return out;
}

EnvelopeFit fit_envelope(const std::vector<double>& s, const std::vector<double>& t) {
  if (s.size() != t.size()) throw std::invalid_argument("fit_envelope: s and t differ in length");
  EnvelopeFit fit;
  fit.points = s.size();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  fit.c = fit.phi_deg = fit.a = fit.b = nan;
  fit.se_a = fit.se_b = fit.cov_ab = nan;
  fit.c_low = fit.c_high = fit.phi_low_deg = fit.phi_high_deg = nan;
  if (fit.points < 2) {
    fit.note = "fewer than two sigma3 values: no envelope";
    return fit;
  }
  const double n = static_cast<double>(fit.points);
  double s_mean = 0.0, t_mean = 0.0;
  for (std::size_t k = 0; k < fit.points; ++k) {
    s_mean += s[k] / n;
    t_mean += t[k] / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < fit.points; ++k) {
    sxx += (s[k] - s_mean) * (s[k] - s_mean);
    sxy += (s[k] - s_mean) * (t[k] - t_mean);
  }
  if (!(sxx > 0.0)) {
    fit.note = "all points at the same s: no envelope";
    return fit;
  }
  fit.b = sxy / sxx;
  fit.a = t_mean - fit.b * s_mean;
  if (!(std::fabs(fit.b) < 1.0)) {
    fit.note = "fitted slope sin(phi) outside (-1, 1): no friction angle";
    return fit;
  }
  fit.valid = true;
  const double root = std::sqrt(1.0 - fit.b * fit.b);  // cos φ
  fit.phi_deg = std::asin(fit.b) * 180.0 / std::numbers::pi;
  fit.c = fit.a / root;
  if (fit.points < 3) {
    fit.note = "two points: the line through them, no interval";
    return fit;
  }
  double ssr = 0.0;
  for (std::size_t k = 0; k < fit.points; ++k) {
    const double r = t[k] - (fit.a + fit.b * s[k]);
    ssr += r * r;
  }
  const double variance = ssr / (n - 2.0);
  fit.se_b = std::sqrt(variance / sxx);
  fit.se_a = std::sqrt(variance * (1.0 / n + s_mean * s_mean / sxx));
  fit.cov_ab = -s_mean * variance / sxx;
  // Delta method: φ = asin b, c = a / √(1−b²).
  const double dphi_db = 1.0 / root;
  const double dc_da = 1.0 / root;
  const double dc_db = fit.a * fit.b / (root * root * root);
  const double se_phi = dphi_db * fit.se_b * 180.0 / std::numbers::pi;
  const double var_c = dc_da * dc_da * fit.se_a * fit.se_a + dc_db * dc_db * fit.se_b * fit.se_b +
                       2.0 * dc_da * dc_db * fit.cov_ab;
  const double se_c = std::sqrt(std::max(var_c, 0.0));
  const double quantile = student_t_quantile(0.975, n - 2.0);
  fit.c_low = fit.c - quantile * se_c;
  fit.c_high = fit.c + quantile * se_c;
  fit.phi_low_deg = fit.phi_deg - quantile * se_phi;
  fit.phi_high_deg = fit.phi_deg + quantile * se_phi;
  fit.has_interval = true;
  return fit;
}

}  // namespace bondlab::dem
