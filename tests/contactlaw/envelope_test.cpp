#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/paper_values.hpp"

namespace bondlab::contactlaw {
namespace {

TEST(Envelope, Eq1PeaksAtThePapersNormalForces) {
  const auto p = paper_rod();
  // R_s0 (1 + m F_n / R_tb)^n, written out independently of the implementation.
  const double expected[] = {3500.0, 3500.0 * std::pow(1.0 + 2000.0 / 2100.0, 0.216),
                             3500.0 * std::pow(1.0 + 4000.0 / 2100.0, 0.216),
                             3500.0 * std::pow(1.0 + 6000.0 / 2100.0, 0.216),
                             3500.0 * std::pow(1.0 + 8000.0 / 2100.0, 0.216)};
  const double printed_kN[] = {3.500, 4.044, 4.407, 4.685, 4.914};  // the table
  for (std::size_t i = 0; i < paper::rod_shear_normal_forces.size(); ++i) {
    const double f_n = paper::rod_shear_normal_forces[i];
    EXPECT_NEAR(peak_shear_strength(p, f_n), expected[i], 1e-9 * expected[i]) << "F_n = " << f_n;
    EXPECT_NEAR(eq1_peak(p, f_n), expected[i], 1e-9 * expected[i]);
    EXPECT_NEAR(peak_shear_strength(p, f_n) / 1e3, printed_kN[i], 0.0005);
    EXPECT_DOUBLE_EQ(residual_shear_strength(p, f_n), 0.2 * f_n);
  }
}

TEST(Envelope, TensionSideOfEq1) {
  const auto p = paper_rod();
  EXPECT_EQ(peak_shear_strength(p, -p.R_tb), 0.0);  // F_n <= -R_tb: nothing left
  EXPECT_EQ(peak_shear_strength(p, -2.0 * p.R_tb), 0.0);
  EXPECT_EQ(peak_shear_strength(p, -0.5 * p.R_tb), p.R_s0);  // -R_tb < F_n <= 0: R_s0
  EXPECT_EQ(peak_shear_strength(p, 0.0), p.R_s0);
  EXPECT_EQ(residual_shear_strength(p, -0.5 * p.R_tb), 0.0);
  EXPECT_EQ(residual_shear_strength(p, 0.0), 0.0);
}

TEST(Envelope, LiteralEq1IsDiscontinuousAtRcbAndTheLawIsNot) {
  const auto p = paper_rod();
  const double below = std::nextafter(p.R_cb, 0.0);
  const double above = std::nextafter(p.R_cb, 1e9);
  // Eq. 1 as printed: 7.37 kN just below R_cb, 12.8 kN just above.
  EXPECT_NEAR(eq1_peak(p, below), 7370.0, 5.0);
  EXPECT_NEAR(eq1_peak(p, above), 12800.0, 1e-6);
  // The law's capped envelope: continuous, and never below the residual.
  EXPECT_NEAR(peak_shear_strength(p, below), peak_shear_strength(p, above), 1e-6);
  for (double f_n = 0.0; f_n < 2.0 * p.R_cb; f_n += 250.0) {
    EXPECT_GE(peak_shear_strength(p, f_n), residual_shear_strength(p, f_n)) << f_n;
  }
  // Literal Eq. 1 lets the residual exceed the peak above the crossover (~33 kN with these values).
  const double crossover = friction_crossover_force(p);
  EXPECT_GT(crossover, 30e3);
  EXPECT_LT(crossover, 36e3);
  EXPECT_NEAR(p.R_s0 * std::pow(1.0 + crossover / p.R_tb, p.n), p.mu * crossover, 1e-6);
  EXPECT_LT(eq1_peak(p, 1.1 * crossover), eq1_residual(p, 1.1 * crossover));
  EXPECT_DOUBLE_EQ(peak_shear_strength(p, 1.1 * crossover), p.mu * 1.1 * crossover);
}

TEST(Envelope, Eq2FormForTheDem) {
  for (const double R_tb : {1.0e3, 2.0e3}) {
    const auto p = paper_dem(R_tb);
    EXPECT_DOUBLE_EQ(p.R_s0, 1.66 * R_tb);
    EXPECT_TRUE(std::isinf(p.R_cb));
    EXPECT_DOUBLE_EQ(p.k_t, 1.5e8);
    EXPECT_DOUBLE_EQ(p.k_c, 1.5e8);
    EXPECT_DOUBLE_EQ(p.k_s, 1.0e8);
    EXPECT_DOUBLE_EQ(p.mu, 0.5);
    const double f_n = 3.0e3;
    EXPECT_NEAR(peak_shear_strength(p, f_n), 1.66 * R_tb * std::pow(1.0 + f_n / R_tb, 0.216), 1e-9);
  }
  // With μ = 0.5 the power law meets friction at a finite force even without crushing.
  EXPECT_TRUE(std::isfinite(friction_crossover_force(paper_dem(1.0e3))));
}

TEST(Envelope, NoBondMeansFrictionOnly) {
  const auto p = paper_dem(0.0);
  EXPECT_EQ(p.R_s0, 0.0);
  EXPECT_EQ(peak_shear_strength(p, 1000.0), 500.0);
  EXPECT_EQ(peak_shear_strength(p, -1000.0), 0.0);
  EXPECT_EQ(eq1_peak(p, 1000.0), 500.0);
}

TEST(Envelope, SampledTableHasBothSidesOfEachJump) {
  const auto p = paper_rod();
  const auto table = sample_envelope(p);
  ASSERT_GT(table.size(), 100u);
  bool saw_zero_strength_at_minus_R_tb = false;
  bool saw_R_s0_just_above = false;
  for (const auto& point : table) {
    if (point.f_n == -p.R_tb) saw_zero_strength_at_minus_R_tb = point.peak == 0.0;
    if (point.f_n > -p.R_tb && point.f_n < -p.R_tb + 1e-6) saw_R_s0_just_above = point.peak == p.R_s0;
  }
  EXPECT_TRUE(saw_zero_strength_at_minus_R_tb);
  EXPECT_TRUE(saw_R_s0_just_above);
  EXPECT_TRUE(std::is_sorted(table.begin(), table.end(), [](auto& a, auto& b) { return a.f_n < b.f_n; }));
}

// sample_envelope's documented range and contents: from -1.25 R_tb to 1.25 R_cb (1.25 × the
// friction crossover when R_cb is infinite, 40 kN when there is none; from -5 % of the upper end
// without a bond), the grid plus both sides of each jump, each point the law's peak and residual
// strengths at its F_n.
TEST(Envelope, SampledTableSpansTheDocumentedRangeWithTheLawsStrengths) {
  const auto check = [](const BondParameters& p, double lower, double upper) {
    const auto table = sample_envelope(p, 400);
    ASSERT_GE(table.size(), 401u);
    EXPECT_LE(table.size(), 401u + 6u);  // at most two points per jump at -R_tb, 0, R_cb
    EXPECT_DOUBLE_EQ(table.front().f_n, lower);
    EXPECT_DOUBLE_EQ(table.back().f_n, upper);
    for (const auto& point : table) {
      EXPECT_EQ(point.peak, peak_shear_strength(p, point.f_n)) << point.f_n;
      EXPECT_EQ(point.residual, residual_shear_strength(p, point.f_n)) << point.f_n;
    }
  };
  const auto rod = paper_rod();
  check(rod, -1.25 * rod.R_tb, 1.25 * rod.R_cb);
  auto no_crushing = paper_rod();
  no_crushing.R_cb = std::numeric_limits<double>::infinity();
  const double crossover = friction_crossover_force(no_crushing);
  ASSERT_TRUE(std::isfinite(crossover));
  check(no_crushing, -1.25 * no_crushing.R_tb, 1.25 * crossover);
  auto unbonded = no_crushing;
  unbonded.R_tb = 0.0;
  unbonded.R_s0 = 0.0;
  ASSERT_FALSE(std::isfinite(friction_crossover_force(unbonded)));
  check(unbonded, -0.05 * 40e3, 40e3);
}

TEST(Parameters, ValidationNamesTheProblem) {
  auto p = paper_rod();
  EXPECT_FALSE(check(p).has_value());
  p.n = 1.5;
  ASSERT_TRUE(check(p).has_value());
  EXPECT_NE(check(p)->find("n must"), std::string::npos);
  p = paper_rod();
  p.k_s = 0.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = paper_rod();
  p.R_cb = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(check(p).has_value());
  p.R_s0 = std::nan("");
  EXPECT_TRUE(check(p).has_value());
}

TEST(Parameters, AccessByName) {
  auto p = paper_rod();
  for (const auto name : kParameterNames) {
    set_parameter(p, name, get_parameter(p, name) * 2.0);
  }
  EXPECT_DOUBLE_EQ(p.k_t, 1.6e8);
  EXPECT_DOUBLE_EQ(p.mu, 0.4);
  EXPECT_THROW(set_parameter(p, "k_x", 1.0), std::out_of_range);
  EXPECT_EQ(parameter_unit("R_s0"), "N");
  EXPECT_EQ(parameter_unit("k_s"), "N/m");
  EXPECT_EQ(parameter_unit("mu"), "");
}

}  // namespace
}  // namespace bondlab::contactlaw
