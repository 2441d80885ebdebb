#include "bondlab/calibration/uncertainty.hpp"

#include <algorithm>
#include <cmath>

#include "bondlab/common/distributions.hpp"

namespace bondlab::calibration {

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
      // Without a count of informing tests (a fit that did not record it): the normal quantile.
      const double quantile =
          tests == 0 ? distributions::normal_quantile(0.975)
                     : distributions::student_t_quantile(0.975, static_cast<double>(e.degrees_of_freedom));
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
