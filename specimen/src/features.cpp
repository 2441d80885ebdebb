#include "bondlab/specimen/features.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace bondlab::specimen {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kStiffnessFraction = 0.3;  // of the peak q: the initial, nearly linear branch

// Least-squares slope of y on x over the indices [first, last).
double slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t first,
             std::size_t last) {
  const double n = static_cast<double>(last - first);
  if (last - first < 2) return kNaN;
  double mx = 0.0, my = 0.0;
  for (std::size_t k = first; k < last; ++k) mx += x[k], my += y[k];
  mx /= n, my /= n;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = first; k < last; ++k)
    sxy += (x[k] - mx) * (y[k] - my), sxx += (x[k] - mx) * (x[k] - mx);
  return sxx > 0.0 ? sxy / sxx : kNaN;
}

double initial_stiffness(const std::vector<double>& e, const std::vector<double>& q, double peak) {
  std::size_t last = 0;
  while (last < q.size() && q[last] <= kStiffnessFraction * peak) ++last;
  return slope(e, q, 0, std::clamp<std::size_t>(last, 2, q.size()));
}

// The points of the peak segment (0.8..1.2 ε_p), widened to the three nearest the peak.
double dilation_rate(const std::vector<double>& e, const std::vector<double>& v, std::size_t at_peak) {
  const double ep = e[at_peak];
  std::size_t first = at_peak, last = at_peak + 1;
  while (first > 0 && e[first - 1] > 0.8 * ep) --first;
  while (last < e.size() && e[last] <= 1.2 * ep) ++last;
  if (last - first < 3) {
    first = std::min(at_peak > 0 ? at_peak - 1 : 0, e.size() - 3);
    last = first + 3;
  }
  return slope(e, v, first, last);
}

}  // namespace

std::string_view to_string(Feature feature) {
  static constexpr std::array<std::string_view, kFeatureCount> names{
      "initial_stiffness", "peak_q",        "peak_axial_strain", "softening",
      "residual_q",        "dilation_rate", "max_dilation",      "final_volumetric_strain"};
  return names.at(static_cast<std::size_t>(feature));
}

std::string_view feature_unit(Feature feature) {
  switch (feature) {
    case Feature::initial_stiffness:
    case Feature::peak_q:
    case Feature::softening:
    case Feature::residual_q: return "Pa";
    default: return "";
  }
}

CurveFeatures curve_features(const std::vector<double>& e, const std::vector<double>& q,
                             const std::vector<double>& v, double residual_window) {
  if (e.size() < 3 || q.size() != e.size() || v.size() != e.size())
    throw std::invalid_argument("curve_features: a curve needs 3 points or more, columns of one length");
  const auto at_peak = static_cast<std::size_t>(std::max_element(q.begin(), q.end()) - q.begin());
  double residual = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < e.size(); ++k)
    if (e[k] >= e.back() - residual_window) residual += q[k], ++n;
  residual /= static_cast<double>(n);  // n ≥ 1: the last point always counts
  CurveFeatures f{};
  f[static_cast<std::size_t>(Feature::initial_stiffness)] = initial_stiffness(e, q, q[at_peak]);
  f[static_cast<std::size_t>(Feature::peak_q)] = q[at_peak];
  f[static_cast<std::size_t>(Feature::peak_strain)] = e[at_peak];
  // A peak within the residual window is a hardening curve's end, not a peak it softens from.
  const bool hardening = e[at_peak] >= e.back() - residual_window;
  f[static_cast<std::size_t>(Feature::softening)] = hardening ? 0.0 : std::max(0.0, q[at_peak] - residual);
  f[static_cast<std::size_t>(Feature::residual_q)] = residual;
  f[static_cast<std::size_t>(Feature::dilation_rate)] = dilation_rate(e, v, at_peak);
  f[static_cast<std::size_t>(Feature::max_dilation)] = *std::max_element(v.begin(), v.end());
  f[static_cast<std::size_t>(Feature::final_volumetric)] = v.back();
  return f;
}

CurveFeatures curve_features(const campaign::MeasuredCurve& curve, double residual_window) {
  return curve_features(curve.axial_strain, curve.q, curve.volumetric_strain, residual_window);
}

CurveFeatures curve_features(const std::vector<dem::SeriesRow>& series, double residual_window) {
  std::vector<double> e, q, v;
  for (const auto& row : series)
    e.push_back(row.axial_strain), q.push_back(row.q), v.push_back(row.volumetric_strain);
  return curve_features(e, q, v, residual_window);
}

std::vector<FeatureComparison> compare_features(const campaign::MeasuredCurve& measured,
                                                const std::vector<std::vector<dem::SeriesRow>>& replicates,
                                                double residual_window) {
  const auto m = curve_features(measured, residual_window);
  // Each replicate read at the measured strains, so that both curves are sampled alike.
  std::vector<CurveFeatures> model;
  for (const auto& series : replicates) {
    campaign::MeasuredCurve sampled{measured.sigma3, measured.axial_strain, {}, {}};
    for (const double e : measured.axial_strain) {
      sampled.q.push_back(campaign::series_at(series, e, false));
      sampled.volumetric_strain.push_back(campaign::series_at(series, e, true));
    }
    model.push_back(curve_features(sampled, residual_window));
  }
  const double r = static_cast<double>(model.size());
  std::vector<FeatureComparison> out;
  for (std::size_t k = 0; k < kFeatureCount; ++k) {
    FeatureComparison c{static_cast<Feature>(k), m[k], 0.0, 0.0, kNaN, false};
    for (const auto& f : model) c.model_mean += f[k] / r;
    for (const auto& f : model) c.model_sd += (f[k] - c.model_mean) * (f[k] - c.model_mean);
    c.model_sd = model.size() > 1 ? std::sqrt(c.model_sd / (r - 1.0)) : 0.0;
    // A spread of rounding size is no scatter: the feature is the same on every replicate.
    if (c.model_sd <= 1e-9 * std::max(std::abs(c.model_mean), std::abs(c.measured))) c.model_sd = 0.0;
    const double scale = c.model_sd * std::sqrt(1.0 + 1.0 / r);
    if (scale > 0.0) c.z = (c.measured - c.model_mean) / scale;
    c.flagged = std::isfinite(c.z) && std::abs(c.z) > 2.0;
    out.push_back(c);
  }
  return out;
}

}  // namespace bondlab::specimen
