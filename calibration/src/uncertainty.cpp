#include "bondlab/calibration/uncertainty.hpp"

#include <algorithm>
#include <cmath>

namespace bondlab::calibration {

double t_quantile_975(std::size_t degrees_of_freedom) {
  // Two-sided 95 % quantiles of Student's t; beyond 30 degrees of freedom the normal value is within
  // 2 % of the truth and is used.
  static constexpr double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                     2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                     2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (degrees_of_freedom == 0) return table[0];
  if (degrees_of_freedom <= 30) return table[degrees_of_freedom - 1];
  return 1.959963984540054;
}

Uncertainty summarise_uncertainty(const JointFitResult& fit, double strong_correlation) {
  Uncertainty out;
  std::vector<std::size_t> estimated;
  for (std::size_t i = 0; i < fit.size(); ++i) {
    const auto& spec = fit.parameters[i];
    ParameterEstimate e;
    e.name = spec.name;
    e.unit = spec.unit;
    e.value = fit.values[i];
    e.fixed = spec.fixed;
    e.at_bound = fit.at_bound[i];
    e.identified = fit.identified[i];
    e.note = spec.note;
    e.standard_error = fit.standard_error(i);
    if (e.standard_error) {
      const std::size_t tests = i < fit.informing_tests.size() ? fit.informing_tests[i] : 0;
      e.degrees_of_freedom = tests > 1 ? tests - 1 : 1;
      const double quantile = tests == 0 ? 1.959963984540054 : t_quantile_975(e.degrees_of_freedom);
      e.ci95_low = std::max(spec.lower, e.value - quantile * *e.standard_error);
      e.ci95_high = std::min(spec.upper, e.value + quantile * *e.standard_error);
      if (*e.standard_error > 0.0) estimated.push_back(i);
    }
    out.parameters.push_back(std::move(e));
  }
  const std::size_t k = estimated.size();
  out.correlation.assign(k * k, 0.0);
  for (std::size_t a = 0; a < k; ++a) {
    out.correlation_names.push_back(fit.parameters[estimated[a]].name);
    for (std::size_t b = 0; b < k; ++b) {
      const std::size_t i = estimated[a], j = estimated[b];
      const double rho = fit.cov(i, j) / std::sqrt(fit.cov(i, i) * fit.cov(j, j));
      out.correlation[a * k + b] = std::clamp(rho, -1.0, 1.0);
      // A tied pair is correlated by construction; naming it would tell the user nothing.
      const bool tied = fit.parameters[i].tied_to == fit.parameters[j].name ||
                        fit.parameters[j].tied_to == fit.parameters[i].name;
      if (b > a && !tied && std::fabs(rho) >= strong_correlation) {
        out.strongly_correlated.push_back(
            {fit.parameters[i].name, fit.parameters[j].name, std::clamp(rho, -1.0, 1.0)});
      }
    }
  }
  std::sort(out.strongly_correlated.begin(), out.strongly_correlated.end(),
            [](const auto& x, const auto& y) { return std::fabs(x.correlation) > std::fabs(y.correlation); });
  return out;
}

}  // namespace bondlab::calibration
