#pragma once
// Probability distributions for every bondlab library, computed with Boost.Math: the quantiles of
// confidence intervals (Student's t, the normal) and the named distributions of scattered
// properties (bond strengths: Weibull, lognormal), with seeded draws that give the same numbers
// for a seed with every compiler and standard library.
//
// The distributions are the standard library's parameter sets (std::weibull_distribution,
// std::lognormal_distribution), so that this header needs no Boost; their quantiles, and so the
// draws, come from Boost.Math, because the standard's own draws are implementation-defined.

#include <cstdint>
#include <random>

namespace bondlab::distributions {

// The t with P(T <= t) = probability under Student's t with `degrees_of_freedom` (> 0; +inf gives
// the normal). std::invalid_argument for a probability outside (0, 1) or degrees of freedom <= 0.
[[nodiscard]] double student_t_quantile(double probability, double degrees_of_freedom);

// The z with P(Z <= z) = probability under the standard normal. std::invalid_argument outside (0, 1).
[[nodiscard]] double normal_quantile(double probability);

// The lognormal with this mean (> 0) and coefficient of variation sd/mean (> 0): its underlying
// normal has σ² = ln(1 + cv²) and μ = ln(mean) − σ²/2. std::invalid_argument otherwise.
[[nodiscard]] std::lognormal_distribution<double> lognormal_with_mean_and_cv(double mean, double cv);

// The Weibull with this mean (> 0) and Weibull modulus m (its shape, > 0): scale λ = mean / Γ(1 + 1/m).
// The usual model of brittle strength: the larger m, the narrower the scatter (cv ≈ 1.2 / m for
// m from 5 to 20). std::invalid_argument otherwise.
[[nodiscard]] std::weibull_distribution<double> weibull_with_mean_and_modulus(double mean, double modulus);

// The value below which a fraction `probability` (in (0, 1)) of the distribution lies.
[[nodiscard]] double quantile(const std::lognormal_distribution<double>& distribution, double probability);
[[nodiscard]] double quantile(const std::weibull_distribution<double>& distribution, double probability);

// Draws by inverting the distribution's CDF at uniforms of std::mt19937_64, whose sequence the C++
// standard fixes: one seed gives the same draws everywhere.
class SeededDraws {
 public:
  explicit SeededDraws(std::uint64_t seed) : engine_(seed) {}

  // Uniform in the open interval (0, 1): 53 random bits, centred in their interval, so that no
  // quantile is ever asked at 0 or 1.
  double uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }

  template <class Distribution>
  double operator()(const Distribution& distribution) {
    return quantile(distribution, uniform());
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace bondlab::distributions
