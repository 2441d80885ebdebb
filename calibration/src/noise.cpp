#include "bondlab/calibration/noise.hpp"

#include <algorithm>
#include <cmath>

namespace bondlab::calibration {

double estimate_noise(const contactlaw::RodCurve& curve) {
  const auto& u = curve.displacement;
  const auto& f = curve.force;
  if (f.size() < 3) return 0.0;
  std::vector<double> scaled;
  scaled.reserve(f.size() - 2);
  for (std::size_t i = 1; i + 1 < f.size(); ++i) {
    const double span = u[i + 1] - u[i - 1];
    const double w = span > 0.0 ? (u[i + 1] - u[i]) / span : 0.5;  // weight of the left neighbour
    const double r = f[i] - (w * f[i - 1] + (1.0 - w) * f[i + 1]);
    scaled.push_back(std::fabs(r) / std::sqrt(1.0 + w * w + (1.0 - w) * (1.0 - w)));
  }
  const auto middle = scaled.begin() + static_cast<std::ptrdiff_t>(scaled.size() / 2);
  std::nth_element(scaled.begin(), middle, scaled.end());
  return 1.482602218505602 * *middle;
}

std::vector<double> estimate_noise(const Dataset& dataset) {
  std::vector<double> sigma;
  sigma.reserve(dataset.tests.size());
  for (const auto& test : dataset.tests) sigma.push_back(estimate_noise(test.curve));
  return sigma;
}

double weighting_noise(const contactlaw::RodCurve& curve, double estimate) {
  double scale = 0.0;
  for (const double f : curve.force) scale = std::max(scale, std::fabs(f));
  return std::max({estimate, 1e-9 * scale, 1e-12});
}

}  // namespace bondlab::calibration
