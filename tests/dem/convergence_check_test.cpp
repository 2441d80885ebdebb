// dem::convergence_check: which settings a halving changes, and how a halved run is judged.
#include "bondlab/dem/convergence_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace bondlab::dem;

TEST(ConvergenceCheck, HalvesTheSettingTheTestRunsWith) {
  Config c = default_config();
  c.inertial_number = 5e-5;
  c.strain_rate = 0.0;
  c.local_damping = 0.7;
  c.contact_damping = 0.0;
  c.time_step = 0.0;
  c.time_step_safety = 0.2;

  auto rate = halved(c, Halving::rate);
  EXPECT_DOUBLE_EQ(rate.config.inertial_number, 2.5e-5);
  ASSERT_EQ(rate.settings.size(), 1u);
  EXPECT_EQ(rate.settings[0], "biaxial.inertial_number=2.5e-05");
  // An explicit strain rate is what the test runs at: that is halved, the inertial number is not.
  c.strain_rate = 0.04;
  rate = halved(c, Halving::rate);
  EXPECT_DOUBLE_EQ(rate.config.strain_rate, 0.02);
  EXPECT_DOUBLE_EQ(rate.config.inertial_number, 5e-5);
  EXPECT_EQ(rate.settings.at(0), "biaxial.strain_rate=0.02");

  auto damping = halved(c, Halving::damping);
  EXPECT_DOUBLE_EQ(damping.config.local_damping, 0.35);
  EXPECT_EQ(damping.settings.size(), 1u);  // no contact damping to halve
  c.contact_damping = 0.2;
  damping = halved(c, Halving::damping);
  EXPECT_DOUBLE_EQ(damping.config.contact_damping, 0.1);
  ASSERT_EQ(damping.settings.size(), 2u);
  EXPECT_EQ(damping.settings[1], "dem.contact_damping=0.1");

  auto step = halved(c, Halving::time_step);
  EXPECT_DOUBLE_EQ(step.config.time_step_safety, 0.1);
  c.time_step = 4e-6;
  step = halved(c, Halving::time_step);
  EXPECT_DOUBLE_EQ(step.config.time_step, 2e-6);
  EXPECT_DOUBLE_EQ(step.config.time_step_safety, 0.2);
}

TEST(ConvergenceCheck, NamesParseAndUnknownOnesDoNot) {
  for (const Halving h : {Halving::rate, Halving::damping, Halving::time_step}) {
    EXPECT_EQ(parse_halving(halving_name(h)), h);
  }
  EXPECT_FALSE(parse_halving("timestep").has_value());
  EXPECT_FALSE(parse_halving("").has_value());
}

TEST(ConvergenceCheck, ChangesAreJudgedAgainstTheTolerances) {
  BiaxialSummary base;
  base.peak_q = 100e3;
  base.residual_q = 50e3;
  base.max_dilation = 0.02;
  BiaxialSummary run = base;
  run.peak_q = 97.5e3;        // -2.5 %: within 3 %
  run.residual_q = 51.0e3;    // +2 %
  run.max_dilation = 0.0205;  // +0.05 % strain
  auto c = compare(base, run, Halving::damping, {"dem.local_damping=0.35"});
  EXPECT_NEAR(c.peak_q_change, -0.025, 1e-12);
  EXPECT_NEAR(c.residual_q_change, 0.02, 1e-12);
  EXPECT_NEAR(c.max_dilation_change, 5e-4, 1e-12);
  EXPECT_TRUE(c.within_tolerance);
  EXPECT_TRUE(convergence_violations(c).empty());

  run.peak_q = 96.0e3;  // -4 %
  run.max_dilation = 0.0215;
  c = compare(base, run, Halving::damping, {});
  EXPECT_FALSE(c.within_tolerance);
  const auto violations = convergence_violations(c);
  ASSERT_EQ(violations.size(), 2u);
  EXPECT_NE(violations[0].find("peak q by -4.00 %"), std::string::npos) << violations[0];
  EXPECT_NE(violations[1].find("dilation by +0.150 % strain"), std::string::npos) << violations[1];

  // A base of no load has no relative change: never reported as converged.
  base.residual_q = 0.0;
  run = base;
  run.residual_q = 1.0;
  c = compare(base, run, Halving::rate, {});
  EXPECT_FALSE(c.within_tolerance);
  EXPECT_TRUE(std::isinf(c.residual_q_change));
}

}  // namespace
