// Stage 2's strength fits against what least squares promises: noise-free peaks give their
// parameters back (also where the friction cap binds), the residual variance and covariance are
// those of the linearised weighted least squares, the profile interval's ends raise the sum of
// squares by t² times the residual variance, and μ and the means carry their textbook standard
// errors.
#include "bondlab/calibration/envelope_fit.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "bondlab/calibration/uncertainty.hpp"
#include "bondlab/common/distributions.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/paper_values.hpp"

namespace bondlab::calibration {
namespace {

namespace cl = bondlab::contactlaw;

cl::BondParameters with(const cl::BondParameters& base, const std::array<double, 3>& strength) {
  auto p = base;
  p.R_s0 = strength[0];
  p.m = strength[1];
  p.n = strength[2];
  return p;
}

// Weighted sum of squares of the peaks about the capped Eq. 1 (contactlaw's) with `strength`.
double sum_of_squares(const std::vector<PeakPoint>& points, const cl::BondParameters& base,
                      const std::array<double, 3>& strength) {
  double ss = 0.0;
  for (const auto& point : points) {
    const double r =
        (cl::peak_shear_strength(with(base, strength), point.normal_force) - point.peak) / point.sigma;
    ss += r * r;
  }
  return ss;
}

// The paper's rod envelope at F_n = 0 ... 8 kN, two specimens each, measured with σ = 30 N and
// offsets of at most 1.5 σ (fixed, of both signs, unrelated to F_n): inside the Huber loss's
// quadratic zone (3 σ), where the fit is plain weighted least squares.
std::vector<PeakPoint> paper_peaks() {
  const auto p = cl::paper_rod();
  const double offsets[] = {1.2, -0.7, -1.4, 0.3, 0.9, -1.1, 0.5, 1.5, -0.4, -0.9};
  std::vector<PeakPoint> points;
  int k = 0;
  for (const double f_n : {0.0, 2000.0, 4000.0, 6000.0, 8000.0}) {
    for (int specimen = 0; specimen < 2; ++specimen, ++k) {
      points.push_back({f_n, cl::peak_shear_strength(p, f_n) + 30.0 * offsets[k], 30.0});
    }
  }
  return points;
}

EnvelopeFitOptions options_for(const cl::BondParameters& p) {
  EnvelopeFitOptions options;
  options.R_tb = p.R_tb;
  options.mu = p.mu;
  return options;
}

TEST(EnvelopeFit, NoiseFreePeaksGiveTheirParametersBackAlsoWhereTheFrictionCapBinds) {
  // Eq. 2 with the DEM's μ = 0.5: above about 5 kN friction exceeds the power law and caps the peak.
  const auto p = cl::paper_dem(1000.0);
  std::vector<PeakPoint> points;
  int capped = 0;
  for (double f_n = -500.0; f_n <= 12000.0; f_n += 500.0) {
    points.push_back({f_n, cl::peak_shear_strength(p, f_n), 10.0});
    capped += p.mu * f_n > p.R_s0 * std::pow(1.0 + p.m * f_n / p.R_tb, p.n);
  }
  ASSERT_GE(capped, 10);
  const auto fit = fit_envelope(points, options_for(p));
  ASSERT_TRUE(fit.converged);
  EXPECT_NEAR(fit.values[0], p.R_s0, 1e-6 * p.R_s0);
  EXPECT_NEAR(fit.values[1], p.m, 1e-6 * p.m);
  EXPECT_NEAR(fit.values[2], p.n, 1e-6 * p.n);
  for (const auto& point : points)
    EXPECT_NEAR(fit.peak(point.normal_force, p.R_tb, p.mu), point.peak, 1e-6 * point.peak);
}

// Eq. 1 is not convex in (m, n): from starts far from the truth (n at its upper bound, m near 0 or
// large) the fit must still find the noise-free peaks' own parameters, the documented reason for its
// several starts in n.
TEST(EnvelopeFit, NoiseFreePeaksAreRecoveredFromStartsFarFromTheTruth) {
  const auto p = cl::paper_rod();
  std::vector<PeakPoint> points;
  for (double f_n = -1500.0; f_n <= 8000.0; f_n += 500.0)
    points.push_back({f_n, cl::peak_shear_strength(p, f_n), 10.0});
  for (const double m_start : {1e-3, 50.0}) {
    for (const double n_start : {1.0, 0.95}) {
      SCOPED_TRACE("start m " + std::to_string(m_start) + ", n " + std::to_string(n_start));
      auto options = options_for(p);
      options.initial = {0.0, m_start, n_start};
      const auto fit = fit_envelope(points, options);
      ASSERT_TRUE(fit.converged);
      EXPECT_NEAR(fit.values[1], p.m, 1e-4 * p.m);
      EXPECT_NEAR(fit.values[2], p.n, 1e-4 * p.n);
    }
  }
}

TEST(EnvelopeFit, ResidualVarianceAndCovarianceAreThoseOfLinearisedWeightedLeastSquares) {
  const auto base = cl::paper_rod();
  const auto points = paper_peaks();
  const auto fit = fit_envelope(points, options_for(base));
  ASSERT_TRUE(fit.converged);
  for (const auto& point : points) {
    const double r = (fit.peak(point.normal_force, base.R_tb, base.mu) - point.peak) / point.sigma;
    ASSERT_LT(std::fabs(r), 3.0) << "outside the Huber loss's quadratic zone: the checks below assume it";
  }
  // s² = SSR / (N − 3).
  const double ssr = sum_of_squares(points, base, fit.values);
  const auto dof = static_cast<double>(points.size() - 3);
  EXPECT_NEAR(fit.residual_variance, ssr / dof, 1e-9 * ssr / dof);
  // Covariance s²(JᵀJ)⁻¹, J the weighted Jacobian of the peaks in (R_s0, m, n), by central differences.
  std::array<std::array<double, 3>, 3> jtj{};
  for (const auto& point : points) {
    std::array<double, 3> row{};
    for (std::size_t a = 0; a < 3; ++a) {
      auto plus = fit.values, minus = fit.values;
      const double h = 1e-6 * std::fabs(fit.values[a]);
      plus[a] += h;
      minus[a] -= h;
      row[a] = (cl::peak_shear_strength(with(base, plus), point.normal_force) -
                cl::peak_shear_strength(with(base, minus), point.normal_force)) /
               (2.0 * h * point.sigma);
    }
    for (std::size_t a = 0; a < 3; ++a) {
      for (std::size_t b = 0; b < 3; ++b) jtj[a][b] += row[a] * row[b];
    }
  }
  // 3×3 inverse by cofactors.
  const auto& m = jtj;
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  ASSERT_GT(det, 0.0);
  std::array<std::array<double, 3>, 3> inverse{};
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t b = 0; b < 3; ++b) {
      const std::size_t r0 = (b + 1) % 3, r1 = (b + 2) % 3, c0 = (a + 1) % 3, c1 = (a + 2) % 3;
      inverse[a][b] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
    }
  }
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t b = 0; b < 3; ++b) {
      const double expected = fit.residual_variance * inverse[a][b];
      const double scale = fit.residual_variance * std::sqrt(inverse[a][a] * inverse[b][b]);
      EXPECT_NEAR(fit.covariance[3 * a + b], expected, 1e-4 * scale) << a << ", " << b;
    }
  }
}

// At each end of the profile interval of m and of n the best fit of the other two parameters raises
// the sum of squares to SSR·(1 + t²/(N − 3)): by t² residual variances.
TEST(EnvelopeFit, ProfileIntervalEndsRaiseTheSumOfSquaresByTSquaredResidualVariances) {
  const auto base = cl::paper_rod();
  const auto points = paper_peaks();
  const auto best = fit_envelope(points, options_for(base));
  ASSERT_TRUE(best.converged);
  const double ssr = sum_of_squares(points, base, best.values);
  const std::size_t dof = points.size() - 3;
  const double t = distributions::student_t_quantile(0.975, static_cast<double>(dof));
  const double threshold = ssr * (1.0 + t * t / static_cast<double>(dof));
  for (const std::size_t which : {std::size_t{1}, std::size_t{2}}) {
    SCOPED_TRACE(which == 1 ? "m" : "n");
    const auto interval = envelope_profile_interval(points, base.R_tb, base.mu, best.values, which, 1e3);
    ASSERT_TRUE(interval);
    EXPECT_LT(interval->low, best.values[which]);
    EXPECT_GT(interval->high, best.values[which]);
    for (const double end : {interval->low, interval->high}) {
      ASSERT_GT(end, which == 1 ? 0.0 : 1e-6);  // a bound would end the search before the threshold
      ASSERT_LT(end, which == 1 ? 1e3 : 1.0);
      auto options = options_for(base);
      options.initial = best.values;
      options.initial[which] = end;
      options.fixed[which] = true;
      const auto profile = fit_envelope(points, options);
      ASSERT_TRUE(profile.converged);
      EXPECT_NEAR(sum_of_squares(points, base, profile.values), threshold, 1e-4 * threshold) << end;
    }
  }
}

TEST(EnvelopeFit, FrictionAndMeansCarryTheirTextbookStandardErrors) {
  // μ: least squares through the origin, b = ΣF r/ΣF², se = √(Σ(r − bF)²/(n − 1)/ΣF²); pairs at
  // F_n <= 0 carry no friction and are left out.
  const std::vector<std::array<double, 2>> pairs{{2000.0, 403.0}, {2000.0, 396.0},  {4000.0, 805.0},
                                                 {4000.0, 792.0}, {6000.0, 1204.0}, {6000.0, 1193.0},
                                                 {0.0, 15.0},     {-1000.0, 3.0}};
  double sfr = 0.0, sff = 0.0;
  for (const auto& [f, r] : pairs) {
    if (f > 0.0) {
      sfr += f * r;
      sff += f * f;
    }
  }
  const double slope = sfr / sff;
  double ss = 0.0;
  for (const auto& [f, r] : pairs) {
    if (f > 0.0) ss += (r - slope * f) * (r - slope * f);
  }
  const auto mu = fit_friction(pairs);
  ASSERT_TRUE(mu);
  EXPECT_EQ(mu->count, 6u);
  EXPECT_NEAR(mu->value, slope, 1e-12 * slope);
  EXPECT_NEAR(mu->stderr_, std::sqrt(ss / 5.0 / sff), 1e-9 * std::sqrt(ss / 5.0 / sff));
  EXPECT_FALSE(fit_friction({{0.0, 1.0}, {-5.0, 2.0}}));
  // A mean and its standard error s/√n.
  const std::vector<double> values{2080.0, 2110.0, 2095.0, 2130.0};
  const auto mean = mean_estimate(values);
  ASSERT_TRUE(mean);
  EXPECT_DOUBLE_EQ(mean->value, 2103.75);
  double s2 = 0.0;
  for (const double v : values) s2 += (v - 2103.75) * (v - 2103.75) / 3.0;
  EXPECT_NEAR(mean->stderr_, std::sqrt(s2 / 4.0), 1e-12 * std::sqrt(s2 / 4.0));
  EXPECT_EQ(mean->count, 4u);
  EXPECT_FALSE(mean_estimate({}));
}

}  // namespace
}  // namespace bondlab::calibration
