// bondlab's one module of distributions (Boost.Math): quantiles against published tables, the named
// strength distributions against their closed forms, seeded draws against their sampling error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "bondlab/common/distributions.hpp"

namespace {

namespace d = bondlab::distributions;

// Tabulated quantiles of Student's t (six decimals, so within 5e-7 of the truth: a tolerance of
// 1e-6 holds them with room for Boost's own rounding), at 1, 2, 5, 30 and 100 degrees of freedom.
constexpr double kDegrees[] = {1, 2, 5, 30, 100};
constexpr double kT975[] = {12.706205, 4.302653, 2.570582, 2.042272, 1.983972};
constexpr double kT95[] = {6.313752, 2.919986, 2.015048, 1.697261, 1.660234};
constexpr double kT995[] = {63.656741, 9.924843, 4.032143, 2.749996, 2.625891};

TEST(Distributions, StudentTQuantilesMatchTheTables) {
  for (std::size_t k = 0; k < std::size(kDegrees); ++k) {
    EXPECT_NEAR(d::student_t_quantile(0.975, kDegrees[k]), kT975[k], 1e-6) << kDegrees[k];
    EXPECT_NEAR(d::student_t_quantile(0.95, kDegrees[k]), kT95[k], 1e-6) << kDegrees[k];
    EXPECT_NEAR(d::student_t_quantile(0.995, kDegrees[k]), kT995[k], 1e-6) << kDegrees[k];
    // Symmetric about 0.
    EXPECT_NEAR(d::student_t_quantile(0.025, kDegrees[k]), -kT975[k], 1e-6) << kDegrees[k];
  }
  EXPECT_DOUBLE_EQ(d::student_t_quantile(0.5, 3.0), 0.0);
}

TEST(Distributions, NormalQuantilesMatchTheTablesAndBoundStudentT) {
  EXPECT_NEAR(d::normal_quantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(d::normal_quantile(0.995), 2.575829, 1e-6);
  EXPECT_NEAR(d::normal_quantile(0.95), 1.644854, 1e-6);
  EXPECT_NEAR(d::normal_quantile(0.1), -1.281552, 1e-6);
  // Infinitely many degrees of freedom are the normal; many are close to it, from above.
  EXPECT_EQ(d::student_t_quantile(0.975, std::numeric_limits<double>::infinity()), d::normal_quantile(0.975));
  const double t_large = d::student_t_quantile(0.975, 1e6);
  EXPECT_GT(t_large, d::normal_quantile(0.975));
  EXPECT_LT(t_large - d::normal_quantile(0.975), 1e-5);  // the 1/ν term: (z³ + z)/(4ν) = 2.4e-6
}

TEST(Distributions, RefuseArgumentsOutsideTheirDomain) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double p : {0.0, 1.0, -0.1, 1.5, nan}) {
    EXPECT_THROW((void)d::student_t_quantile(p, 3.0), std::invalid_argument) << p;
    EXPECT_THROW((void)d::normal_quantile(p), std::invalid_argument) << p;
  }
  for (const double dof : {0.0, -1.0, nan}) {
    EXPECT_THROW((void)d::student_t_quantile(0.975, dof), std::invalid_argument) << dof;
  }
  EXPECT_THROW((void)d::lognormal_with_mean_and_cv(0.0, 0.2), std::invalid_argument);
  EXPECT_THROW((void)d::lognormal_with_mean_and_cv(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)d::weibull_with_mean_and_modulus(-1.0, 10.0), std::invalid_argument);
  EXPECT_THROW((void)d::weibull_with_mean_and_modulus(1.0, nan), std::invalid_argument);
  EXPECT_THROW((void)d::quantile(d::weibull_with_mean_and_modulus(1.0, 10.0), 1.0), std::invalid_argument);
}

TEST(Distributions, LognormalHasTheRequestedMeanAndCv) {
  const double mean = 2100.0, cv = 0.2;  // R_tb of the paper's rods, 20 % scatter
  const auto lognormal = d::lognormal_with_mean_and_cv(mean, cv);
  const double m = lognormal.m(), s = lognormal.s();
  EXPECT_NEAR(std::exp(m + 0.5 * s * s), mean, 1e-12 * mean);
  EXPECT_NEAR(std::sqrt(std::expm1(s * s)), cv, 1e-12);
  // Q(p) = exp(μ + σ z_p), z_0.975 tabulated to six decimals: relative error below σ·5e-7.
  EXPECT_NEAR(d::quantile(lognormal, 0.975), std::exp(m + s * 1.959964), 1e-6 * mean);
  EXPECT_NEAR(d::quantile(lognormal, 0.5), std::exp(m), 1e-12 * mean);
}

TEST(Distributions, WeibullHasTheRequestedMeanAndModulus) {
  const double mean = 2100.0, modulus = 10.0;
  const auto weibull = d::weibull_with_mean_and_modulus(mean, modulus);
  EXPECT_EQ(weibull.a(), modulus);
  EXPECT_NEAR(weibull.b() * std::tgamma(1.0 + 1.0 / modulus), mean, 1e-12 * mean);
  // Q(p) = λ (−ln(1 − p))^(1/m).
  for (const double p : {0.01, 0.1, 0.5, 0.9, 0.99}) {
    EXPECT_NEAR(d::quantile(weibull, p), weibull.b() * std::pow(-std::log1p(-p), 1.0 / modulus), 1e-10 * mean)
        << p;
  }
}

TEST(Distributions, SeededDrawsAreReproducibleAndFollowTheirDistribution) {
  // std::mt19937_64's 10000th output from the default seed is fixed by the C++ standard.
  d::SeededDraws standard(5489u);
  for (int k = 1; k < 10000; ++k) (void)standard.uniform();
  EXPECT_EQ(standard.uniform(), (static_cast<double>(9981545732273789042ull >> 11) + 0.5) * 0x1.0p-53);

  const double mean = 2100.0;
  const auto weibull = d::weibull_with_mean_and_modulus(mean, 10.0);
  const auto lognormal = d::lognormal_with_mean_and_cv(mean, 0.2);
  d::SeededDraws a(42), b(42), c(43);
  const std::size_t n = 20000;
  std::vector<double> w, l;
  bool same = true, different = false;
  for (std::size_t k = 0; k < n; ++k) {
    w.push_back(a(weibull));
    same = same && b(weibull) == w.back();
    different = different || c(weibull) != w.back();
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(different);
  for (std::size_t k = 0; k < n; ++k) l.push_back(a(lognormal));
  // Sample mean within 4 standard errors (cv·mean/√n); sample cv within 4 standard errors of a
  // standard deviation, √((κ − 1)/(4n)) relative, κ the kurtosis (3.57 for m = 10, 3.66 for the
  // lognormal at cv 0.2): 2.3 % for both.
  const double weibull_cv = std::sqrt(std::tgamma(1.2) / std::pow(std::tgamma(1.1), 2) - 1.0);  // 0.1203
  const auto check = [&](const std::vector<double>& x, double cv, double cv_tolerance) {
    double sum = 0.0, squares = 0.0;
    for (const double v : x) sum += v;
    const double sample_mean = sum / static_cast<double>(n);
    for (const double v : x) squares += (v - sample_mean) * (v - sample_mean);
    const double sample_cv = std::sqrt(squares / static_cast<double>(n - 1)) / sample_mean;
    EXPECT_NEAR(sample_mean, mean, 4.0 * cv * mean / std::sqrt(static_cast<double>(n)));
    EXPECT_NEAR(sample_cv / cv, 1.0, cv_tolerance);
  };
  check(w, weibull_cv, 0.023);
  check(l, 0.2, 0.023);
}

}  // namespace
