#include "bondlab/common/distributions.hpp"

#include <boost/math/distributions/lognormal.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/distributions/weibull.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bondlab::distributions {
namespace {

// Checked here, so that Boost.Math's own errors (std::domain_error, std::overflow_error) never
// escape: it is never asked outside its domain.
void require_probability(double probability, const char* function) {
  if (!(probability > 0.0 && probability < 1.0))
    throw std::invalid_argument(std::string(function) + ": the probability must lie in (0, 1), got " +
                                std::to_string(probability));
}

void require_positive(double value, const char* function, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(function) + ": " + what + " must be positive and finite, got " +
                                std::to_string(value));
}

}  // namespace

double student_t_quantile(double probability, double degrees_of_freedom) {
  require_probability(probability, "student_t_quantile");
  if (!(degrees_of_freedom > 0.0))
    throw std::invalid_argument("student_t_quantile: the degrees of freedom must be > 0, got " +
                                std::to_string(degrees_of_freedom));
  if (std::isinf(degrees_of_freedom)) return normal_quantile(probability);
  return boost::math::quantile(boost::math::students_t(degrees_of_freedom), probability);
}

double normal_quantile(double probability) {
  require_probability(probability, "normal_quantile");
  return boost::math::quantile(boost::math::normal(0.0, 1.0), probability);
}

std::lognormal_distribution<double> lognormal_with_mean_and_cv(double mean, double cv) {
  require_positive(mean, "lognormal_with_mean_and_cv", "the mean");
  require_positive(cv, "lognormal_with_mean_and_cv", "the coefficient of variation");
  const double variance = std::log1p(cv * cv);  // σ² of ln X
  return std::lognormal_distribution<double>(std::log(mean) - 0.5 * variance, std::sqrt(variance));
}

std::weibull_distribution<double> weibull_with_mean_and_modulus(double mean, double modulus) {
  require_positive(mean, "weibull_with_mean_and_modulus", "the mean");
  require_positive(modulus, "weibull_with_mean_and_modulus", "the Weibull modulus");
  return std::weibull_distribution<double>(modulus, mean / std::tgamma(1.0 + 1.0 / modulus));
}

double quantile(const std::lognormal_distribution<double>& distribution, double probability) {
  require_probability(probability, "quantile (lognormal)");
  return boost::math::quantile(boost::math::lognormal(distribution.m(), distribution.s()), probability);
}

double quantile(const std::weibull_distribution<double>& distribution, double probability) {
  require_probability(probability, "quantile (Weibull)");
  return boost::math::quantile(boost::math::weibull(distribution.a(), distribution.b()), probability);
}

}  // namespace bondlab::distributions
