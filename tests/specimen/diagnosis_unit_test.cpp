// The specimen diagnosis's pieces without the DEM: the features of analytic curves, the features
// measured against replicates, the candidate effects and their ranges, the signature of one model
// against another in noise units, and generation 0 of a search started away from the box centre.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "bondlab/specimen/diagnosis.hpp"
#include "bondlab/specimen/features.hpp"
#include "bondlab/specimen/fit.hpp"
#include "triaxial_curves.hpp"

namespace {

namespace sp = bondlab::specimen;
namespace cp = bondlab::campaign;

double feature(const sp::CurveFeatures& f, sp::Feature which) { return f[static_cast<std::size_t>(which)]; }

// q: linear (E = 10 MPa) to the peak 100 kPa at 1 %, linear softening to 60 kPa at 2 %, then flat to
// 4 %; ε_v: contraction −0.1 ε_a to 0.5 %, then dilation at rate 0.5 to 2 %, then constant.
cp::MeasuredCurve analytic_curve() {
  cp::MeasuredCurve c;
  c.sigma3 = 100e3;
  for (int k = 0; k <= 80; ++k) {
    const double e = 0.0005 * k;
    c.axial_strain.push_back(e);
    c.q.push_back(e <= 0.01 ? 1e7 * e : e <= 0.02 ? 100e3 - 4e6 * (e - 0.01) : 60e3);
    c.volumetric_strain.push_back(e <= 0.005 ? -0.1 * e : -0.0005 + 0.5 * (std::min(e, 0.02) - 0.005));
  }
  return c;
}

TEST(SpecimenFeatures, AnalyticCurveGivesItsFeatures) {
  const auto f = sp::curve_features(analytic_curve(), 0.01);
  EXPECT_NEAR(feature(f, sp::Feature::initial_stiffness), 1e7, 1.0);
  EXPECT_DOUBLE_EQ(feature(f, sp::Feature::peak_q), 100e3);
  EXPECT_NEAR(feature(f, sp::Feature::peak_strain), 0.01, 1e-12);
  EXPECT_NEAR(feature(f, sp::Feature::residual_q), 60e3, 1e-6);
  EXPECT_NEAR(feature(f, sp::Feature::softening), 40e3, 1e-6);
  EXPECT_NEAR(feature(f, sp::Feature::dilation_rate), 0.5, 1e-9);
  EXPECT_NEAR(feature(f, sp::Feature::max_dilation), 0.007, 1e-12);
  EXPECT_NEAR(feature(f, sp::Feature::final_volumetric), 0.007, 1e-12);
}

TEST(SpecimenFeatures, HardeningCurveHasNoSoftening) {
  cp::MeasuredCurve c;
  for (int k = 0; k <= 20; ++k) {
    const double e = 0.001 * k;
    c.axial_strain.push_back(e);
    c.q.push_back(50e3 * (1.0 - std::exp(-e / 0.005)));
    c.volumetric_strain.push_back(-0.2 * e);
  }
  const auto f = sp::curve_features(c, 0.005);
  EXPECT_DOUBLE_EQ(feature(f, sp::Feature::peak_strain), 0.02);
  EXPECT_DOUBLE_EQ(feature(f, sp::Feature::softening), 0.0);
  EXPECT_NEAR(feature(f, sp::Feature::dilation_rate), -0.2, 1e-9);
  EXPECT_DOUBLE_EQ(feature(f, sp::Feature::max_dilation), 0.0);
  EXPECT_THROW((void)sp::curve_features(std::vector<double>{0.0, 0.1}, {1.0, 2.0}, {0.0, 0.0}, 0.01),
               std::invalid_argument);
}

TEST(SpecimenFeatures, ComparisonFlagsWhatLiesBeyondTheReplicateScatter) {
  const auto measured = bondlab::testing::measured_curve(100e3);
  // Replicates 1 kPa either side of the measured curve: sd of the peak √2 kPa.
  const std::vector<std::vector<bondlab::dem::SeriesRow>> close{
      bondlab::testing::series_of(measured, 1e3, 0.0), bondlab::testing::series_of(measured, -1e3, 0.0)};
  for (const auto& c : sp::compare_features(measured, close, 0.01)) {
    EXPECT_FALSE(c.flagged) << sp::to_string(c.feature);
    if (c.feature == sp::Feature::peak_q) {
      EXPECT_NEAR(c.model_sd, std::sqrt(2.0) * 1e3, 1e-6);
    }
  }
  // The same replicates 10 kPa below: the peak and residual q lie 10 kPa / (√2 kPa · √1.5) = 5.8 sd off.
  const std::vector<std::vector<bondlab::dem::SeriesRow>> low{
      bondlab::testing::series_of(measured, -9e3, 0.0), bondlab::testing::series_of(measured, -11e3, 0.0)};
  for (const auto& c : sp::compare_features(measured, low, 0.01)) {
    const bool strength = c.feature == sp::Feature::peak_q || c.feature == sp::Feature::residual_q;
    EXPECT_EQ(c.flagged, strength) << sp::to_string(c.feature);
    if (c.feature == sp::Feature::peak_q) {
      EXPECT_NEAR(c.z, 10.0 / (std::sqrt(2.0) * std::sqrt(1.5)), 1e-6);
    }
  }
}

TEST(SpecimenDiagnosisCandidates, SwitchableParametersWithDefaultAndGivenRanges) {
  const auto all = sp::candidate_effects({}, {});
  EXPECT_GE(all.size(), 5U);
  const auto rolling = sp::candidate_effects({"rolling_friction"}, {"effects.rolling_friction.mu_r=0:0.3"});
  ASSERT_EQ(rolling.size(), 1U);
  ASSERT_EQ(rolling[0].parameters.size(), 2U);  // k_r and mu_r switch it on
  EXPECT_EQ(rolling[0].parameters[0].key, "effects.rolling_friction.k_r");
  EXPECT_DOUBLE_EQ(rolling[0].parameters[0].high, 2e3);  // 4 × the typical 500 N·m/rad
  EXPECT_DOUBLE_EQ(rolling[0].parameters[1].high, 0.3);  // as given
  const auto scatter = sp::candidate_effects({"strength_scatter"}, {});
  ASSERT_EQ(scatter[0].parameters.size(), 1U);  // cv only: the modulus and seed are shapes
  EXPECT_EQ(scatter[0].parameters[0].key, "effects.strength_scatter.cv");
  EXPECT_THROW((void)sp::candidate_effects({"no_such_effect"}, {}), bondlab::InputError);
  EXPECT_THROW((void)sp::candidate_effects({"rolling_friction"}, {"effects.rolling_friction.mu_r=0.1:0.3"}),
               bondlab::InputError);  // the range must hold the effect off
  EXPECT_THROW((void)sp::candidate_effects({"rolling_friction"}, {"effects.strength_scatter.cv=0:1"}),
               bondlab::InputError);  // not a candidate's parameter
  EXPECT_THROW((void)sp::candidate_effects({"rolling_friction"}, {"contact.mu=0:1"}), bondlab::InputError);
}

TEST(SpecimenDiagnosisSignature, ModelsApartInNoiseUnits) {
  const auto measured = bondlab::testing::measured_curve(100e3);
  sp::CurveSet a{100e3, {bondlab::testing::series_of(measured, 0.0, 0.0)}};
  sp::CurveSet b{100e3, {bondlab::testing::series_of(measured, 3e3, 0.0)}};
  sp::NoiseModel noise;
  noise.replicates = 1;
  for (const auto segment : cp::kCurveSegments)
    noise.terms.push_back({100e3, segment, 0, 0, 0, 0, 0, 0, 1e3, 1e-3});
  const auto same = sp::signature({measured}, {a}, {a}, noise, 0.01);
  EXPECT_DOUBLE_EQ(same.z2, 0.0);
  const auto apart = sp::signature({measured}, {a}, {b}, noise, 0.01);
  EXPECT_NEAR(apart.z2, 9.0, 1e-6);  // 3 kPa over a 1 kPa noise, in every segment of q
  EXPECT_FALSE(apart.volumetric);
}

TEST(SpecimenSearch, GenerationZeroStartsWhereItIsToldAndDrawsWithinTheSpread) {
  sp::FitOptions options;
  options.seed = 7;
  const auto centred = sp::generation_zero(2, 6, options);
  ASSERT_EQ(centred.size(), 6U);
  EXPECT_EQ(centred[0], (std::vector<double>{0.5, 0.5}));
  options.initial = {{0.2, 0.0}, {0.2, 1.0}};
  options.spread = {0.1, 1.0};
  const auto started = sp::generation_zero(2, 8, options);
  ASSERT_EQ(started.size(), 8U);
  EXPECT_EQ(started[0], options.initial[0]);
  EXPECT_EQ(started[1], options.initial[1]);
  bool wide = false;
  for (std::size_t k = 2; k < started.size(); ++k) {
    EXPECT_GE(started[k][0], 0.1);
    EXPECT_LE(started[k][0], 0.3);
    wide = wide || started[k][1] > 0.5;
  }
  EXPECT_TRUE(wide);  // the effect's coordinate is drawn over the whole box
  EXPECT_EQ(sp::generation_zero(2, 8, options), started);  // from the seed alone
}

}  // namespace
