// dem::analysis: per-test scalars from a series, Student t quantiles, Mohr-Coulomb envelope fits.
#include "bondlab/dem/analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using namespace bondlab::dem;

SeriesRow row(double strain, double q, double p, double ev, std::int64_t intact, std::int64_t broken_t,
              std::int64_t broken_s) {
  SeriesRow r;
  r.axial_strain = strain;
  r.q = q;
  r.p = p;
  r.volumetric_strain = ev;
  r.bonds_intact = intact;
  r.bonds_broken_tension = broken_t;
  r.bonds_broken_shear = broken_s;
  return r;
}

TEST(Analysis, ScalarsOfASeries) {
  // 0..10 % axial strain: q peaks at 2 %, then softens to a plateau of 60 kPa from 8 %.
  std::vector<SeriesRow> series;
  for (int k = 0; k <= 100; ++k) {
    const double e = 0.001 * k;
    double q = e <= 0.02 ? 100e3 * e / 0.02 : std::max(60e3, 100e3 - 40e3 * (e - 0.02) / 0.06);
    const double ev = e < 0.01 ? -0.2 * e : -0.002 + 0.3 * (e - 0.01);
    series.push_back(row(e, q, 100e3 + q, ev, 100 - k / 2, k / 4, k / 4 - k / 8));
  }
  const auto s = analyse_series(series, 0.02);
  // The peak of the curve smoothed over kPeakWindow (0.25 %: three rows 0.1 % apart): the window
  // centred at 2.1 % (2.0, 2.1, 2.2 %) beats the one at 2.0 % (1.9, 2.0, 2.1 %).
  const auto q_at = [&](int k) { return series[static_cast<std::size_t>(k)].q; };
  EXPECT_NEAR(s.peak_q, (q_at(20) + q_at(21) + q_at(22)) / 3.0, 1e-6);
  EXPECT_DOUBLE_EQ(s.axial_strain_at_peak, 0.021);
  EXPECT_DOUBLE_EQ(s.p_at_peak, 100e3 + q_at(21));
  EXPECT_NEAR(s.residual_q, 60e3, 1e-6);  // rows 8 %..10 %, all on the plateau
  EXPECT_NEAR(s.residual_p, 160e3, 1e-6);
  EXPECT_NEAR(s.min_volumetric_strain, -0.002, 1e-12);
  EXPECT_NEAR(s.axial_strain_at_min_volumetric, 0.01, 1e-12);
  EXPECT_NEAR(s.final_volumetric_strain, -0.002 + 0.3 * 0.09, 1e-12);
  EXPECT_EQ(s.bonds_formed, 100);
  EXPECT_EQ(s.bonds_broken, 25 + 25 - 12);
  EXPECT_DOUBLE_EQ(s.bonds_broken_fraction, 0.38);
  // A window wider than the test averages every row; an unbonded test has fraction 0.
  std::vector<SeriesRow> flat{row(0.0, 10.0, 0, 0, 0, 0, 0), row(0.01, 30.0, 0, 0, 0, 0, 0)};
  EXPECT_DOUBLE_EQ(analyse_series(flat, 0.5).residual_q, 20.0);
  EXPECT_DOUBLE_EQ(analyse_series(flat, 0.5).bonds_broken_fraction, 0.0);
  EXPECT_THROW((void)analyse_series({}, 0.02), std::invalid_argument);
  EXPECT_THROW((void)analyse_series(flat, 0.0), std::invalid_argument);
}

TEST(Analysis, StudentTQuantilesMatchTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.3027, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 5), 2.5706, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.2281, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.95, 3), 2.3534, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 1e6), 1.95996, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.025, 4), -2.7764, 1e-4);
}

TEST(Analysis, EnvelopeThroughExactPointsRecoversCohesionAndFriction) {
  const double c = 25e3, phi = 32.0 * std::numbers::pi / 180.0;
  std::vector<double> s{60e3, 120e3, 230e3}, t;
  for (const double x : s) t.push_back(c * std::cos(phi) + x * std::sin(phi));
  const auto fit = fit_envelope(s, t);
  ASSERT_TRUE(fit.valid);
  ASSERT_TRUE(fit.has_interval);
  EXPECT_NEAR(fit.c, c, 1e-6);
  EXPECT_NEAR(fit.phi_deg, 32.0, 1e-9);
  EXPECT_NEAR(fit.c_high - fit.c_low, 0.0, 1e-3);  // a perfect fit: no scatter, no width
  // Two points: the line through them, no interval.
  const auto two = fit_envelope({s[0], s[2]}, {t[0], t[2]});
  ASSERT_TRUE(two.valid);
  EXPECT_FALSE(two.has_interval);
  EXPECT_NEAR(two.c, c, 1e-6);
  EXPECT_TRUE(std::isnan(two.c_low));
  EXPECT_NE(two.note.find("two points"), std::string::npos);
  EXPECT_FALSE(fit_envelope({s[0]}, {t[0]}).valid);
  EXPECT_FALSE(fit_envelope({s[0], s[0]}, {t[0], t[1]}).valid);
  EXPECT_FALSE(fit_envelope({0.0, 1.0}, {0.0, 2.0}).valid);  // slope 2: no angle
}

// The 95 % intervals cover the true c and φ in about 95 % of noisy campaigns (four σ3 values).
TEST(Analysis, EnvelopeIntervalsHaveTheirCoverage) {
  const double c = 40e3, phi = 28.0 * std::numbers::pi / 180.0;
  const std::vector<double> s{50e3, 100e3, 150e3, 200e3};
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 1.5e3);
  int covered_c = 0, covered_phi = 0;
  constexpr int trials = 4000;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> t;
    for (const double x : s) t.push_back(c * std::cos(phi) + x * std::sin(phi) + noise(random));
    const auto fit = fit_envelope(s, t);
    ASSERT_TRUE(fit.has_interval);
    covered_c += fit.c_low <= c && c <= fit.c_high;
    covered_phi += fit.phi_low_deg <= 28.0 && 28.0 <= fit.phi_high_deg;
  }
  EXPECT_NEAR(covered_c / static_cast<double>(trials), 0.95, 0.015);
  EXPECT_NEAR(covered_phi / static_cast<double>(trials), 0.95, 0.015);
}

}  // namespace
