// Outliers judged by leave-one-out against what all the other tests predict (calibration/outliers.hpp),
// and effects the base parameters absorb (diagnosis/where_they_differ.hpp), on the lab-like kinds made
// for them (calibration::lab_like_options): a defective specimen is named with one and with two
// specimens per normal force, left out of the fit and the search, and the verdict says what keeping it
// would change; no test is named on data with honest specimen scatter (4-6 %); of three effects, the
// residual cohesion that μ absorbs is found third; a misfit left far above the noise is said.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bondlab/calibration/features.hpp"
#include "bondlab/calibration/outliers.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/diagnosis/diagnose.hpp"
#include "bondlab/diagnosis/diagnosis_json.hpp"

namespace bondlab::diagnosis {
namespace {

namespace cal = bondlab::calibration;

const std::vector<std::string> kBuiltins{
    "shear_softening",         "crush_restiffening", "prepeak_nonlinearity",
    "normal_stiffening",       "residual_cohesion",  "tension_softening",
    "tensile_shear_weakening", "seating_slack",      "slip_weakening_friction"};

cal::SyntheticOptions small(std::string_view kind, std::uint64_t seed) {
  auto options = cal::lab_like_options(kind, seed);
  options.samples_per_test = 150;  // small, so that the suite stays fast
  return options;
}

DiagnoseOptions pool(std::vector<std::string> effects = kBuiltins) {
  DiagnoseOptions options;
  options.effects = std::move(effects);
  return options;
}

TEST(LabLikeGenerators, TheDefectiveKindsDrawOneShearSpecimenAtHalfStrength) {
  for (const auto kind : {"defective-single", "defective-pair"}) {
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
      const auto options = small(kind, seed);
      ASSERT_TRUE(options.defect.has_value());
      EXPECT_EQ(options.replicates, std::string(kind) == "defective-single" ? 1 : 2);
      const auto data = cal::make_base_dataset(options);
      const auto t = data.find(options.defect->test_id);
      ASSERT_LT(t, data.tests.size()) << options.defect->test_id;
      EXPECT_EQ(data.tests[t].type(), contactlaw::TestType::shear);
      // The law's strength at its F_n with R_tb and R_s0 halved (Eq. 1 through R_s0 and F_n/R_tb), within
      // five standard deviations of the 4 % scatter of both (sqrt(1 + n²) of it in R_sb).
      auto halved = options.law;
      halved.R_tb *= 0.5;
      halved.R_s0 *= 0.5;
      const double expected = contactlaw::peak_shear_strength(halved, data.tests[t].normal_force());
      const double spread = 0.04 * std::sqrt(1.0 + halved.n * halved.n);
      EXPECT_NEAR(cal::analyse_test(data.tests[t]).features.peak_force / expected, 1.0, 5.0 * spread)
          << kind << " seed " << seed << " " << options.defect->test_id;
    }
  }
  auto options = small("defective-pair", 1);
  options.replicates = 1;
  options.defect = cal::DefectiveSpecimen{"S4kN-b", 0.5};
  EXPECT_THROW((void)cal::make_base_dataset(options), std::invalid_argument)
      << "no S4kN-b with one replicate";
  const auto four = cal::lab_like_options("four-effects", 1);
  EXPECT_EQ(four.effects.size(), 4u);
}

// The defective specimen of each seed (its position drawn from the seed: F_n = 0, 8 and 6 kN for
// seeds 1-3, the ends of the envelope among them) is the one outlier, with one and with two specimens
// per normal force.
TEST(LeaveOneOut, TheDefectiveSpecimenIsFoundWithOneOrTwoSpecimensPerNormalForce) {
  for (const auto kind : {"defective-single", "defective-pair"}) {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
      const auto options = small(kind, seed);
      const auto data = cal::make_base_dataset(options);
      const auto outliers = cal::find_outliers(data, cal::analyse_dataset(data));
      ASSERT_EQ(outliers.size(), 1u) << kind << " seed " << seed;
      EXPECT_EQ(outliers[0].test_id, options.defect->test_id) << kind << " seed " << seed;
      EXPECT_EQ(outliers[0].feature, "peak");
      // R_tb and R_s0 halved put R_sb 50 % (F_n = 0) to 43 % (F_n = 8 kN) below the law, give or take
      // the 4 % scatter of the specimen and of the others' prediction (five standard deviations of each).
      EXPECT_GT(outliers[0].deviation, -0.50 - 5.0 * 0.04 * std::sqrt(2.0)) << outliers[0].describe();
      EXPECT_LT(outliers[0].deviation, -0.43 + 5.0 * 0.04 * std::sqrt(2.0)) << outliers[0].describe();
      EXPECT_LE(outliers[0].robust_z, -cal::kOutlierZ);
      EXPECT_EQ(outliers[0].replicates > 0.0, options.replicates > 1) << outliers[0].describe();
    }
  }
}

TEST(LeaveOneOut, TheDiagnosisLeavesTheDefectOutAndSaysWhatKeepingItChanges) {
  for (const auto kind : {"defective-single", "defective-pair"}) {
    const auto options = small(kind, 2);
    const auto& defect = options.defect->test_id;
    const auto d = diagnose(cal::make_base_dataset(options), pool());
    ASSERT_EQ(d.outliers.size(), 1u) << d.verdict;
    EXPECT_EQ(d.outliers[0].test_id, defect);
    EXPECT_EQ(d.data.find(defect), d.data.tests.size()) << "left out of the fit and the search";
    EXPECT_TRUE(d.missing_effects.empty()) << d.verdict;
    EXPECT_NE(d.verdict.find("Outlier test, left out of the fit and the effect search: " + defect),
              std::string::npos)
        << d.verdict;
    ASSERT_TRUE(d.outliers_kept.has_value());
    EXPECT_NE(d.verdict.find("Kept in the fit, it would"), std::string::npos) << d.verdict;
    // The diagnosis with the defect kept is a diagnosis of one more test: its base law misses by a
    // different rmse, which the verdict quotes.
    EXPECT_GT(d.outliers_kept->base_rmse, 0.0);
    EXPECT_NE(d.outliers_kept->base_rmse, d.base.rmse);
    const auto json = to_json(d);
    EXPECT_EQ(json["outlier_tests"][0]["test_id"], defect);
    EXPECT_TRUE(json["outliers_kept"].is_object());
  }
}

// Honest specimen scatter of the strengths, 4, 5 and 6 %, with one and with two specimens per normal
// force: 60 datasets, no outlier.
TEST(LeaveOneOut, NoneIsNamedOnDataWithHonestSpecimenScatter) {
  int datasets = 0;
  for (const int replicates : {1, 2}) {
    for (const double scatter : {0.04, 0.05, 0.06}) {
      for (std::uint64_t seed = 201; seed <= 210; ++seed) {
        auto options = small("specimen-scatter", seed);
        options.replicates = replicates;
        options.strength_scatter = scatter;
        const auto data = cal::make_base_dataset(options);
        for (const auto& o : cal::find_outliers(data, cal::analyse_dataset(data)))
          ADD_FAILURE() << replicates << " per F_n, scatter " << scatter << ", seed " << seed << ": "
                        << o.describe();
        ++datasets;
      }
    }
  }
  EXPECT_EQ(datasets, 60);
  // ... and the diagnosis, which searches them the same way, names none either.
  auto options = small("specimen-scatter", 211);
  options.replicates = 1;
  options.strength_scatter = 0.06;
  const auto d = diagnose(cal::make_base_dataset(options), pool());
  EXPECT_TRUE(d.outliers.empty()) << d.verdict;
  EXPECT_FALSE(d.outliers_kept.has_value());
}

// Softening, crushing with re-stiffening and a residual cohesion (c_r = 350 N under F_n > 0). μ
// absorbs the cohesion in part, so that once softening is in it leaves no flagged segment of its own:
// it is supported only where it and the selection differ — the residual plateaus, whose intercept
// c_r + μ F_n no μ F_n gives — against the selection refitted there specimen by specimen. The flagged
// crushing goes first; the cohesion is found third.
TEST(AbsorbedEffects, TheResidualCohesionOfThreeEffectsIsFoundThird) {
  const auto d = diagnose(cal::make_base_dataset(small("three-effects", 3)), pool());
  ASSERT_EQ(d.missing_effects.size(), 3u) << d.verdict;
  EXPECT_EQ(d.missing_effects[0], "shear_softening") << d.verdict;
  EXPECT_EQ(d.missing_effects[1], "crush_restiffening") << d.verdict;
  EXPECT_EQ(d.missing_effects[2], "residual_cohesion") << d.verdict;
  ASSERT_GE(d.steps.size(), 2u);
  const auto& second = d.steps[1].candidates;
  const auto cohesion = std::find_if(second.begin(), second.end(),
                                     [](const auto& c) { return c.effect->name() == "residual_cohesion"; });
  ASSERT_NE(cohesion, second.end());
  ASSERT_TRUE(cohesion->where_they_differ.has_value()) << "the flagged segments alone do not support it";
  EXPECT_TRUE(cohesion->supported_where_they_differ);
  EXPECT_LE(cohesion->where_they_differ->delta_bic, DiagnoseOptions{}.support_delta_bic);
  const auto& segments = cohesion->where_they_differ->segments;
  EXPECT_TRUE(std::any_of(segments.begin(), segments.end(),
                          [](const auto& s) { return s.find("shear/residual/") == 0; }));
  // What is left is specimen scatter: the base law's 6.9 σ fall to about that of a base-law dataset.
  EXPECT_LT(d.final_model.rmse_in_noise, 1.5) << d.verdict;
  EXPECT_EQ(d.verdict.find("still unexplained"), std::string::npos) << d.verdict;
}

// With crushing and re-stiffening not among the candidates, the compression misfit stays: the final
// misfit is far above the noise with that segment left, and the verdict says so.
TEST(AbsorbedEffects, AMisfitLeftFarAboveTheNoiseIsSaidStillUnexplained) {
  auto without_crushing = kBuiltins;
  std::erase(without_crushing, "crush_restiffening");
  const auto d = diagnose(cal::make_base_dataset(small("three-effects", 3)), pool(without_crushing));
  ASSERT_FALSE(d.missing_effects.empty()) << d.verdict;
  ASSERT_FALSE(d.unexplained.empty()) << d.verdict;
  EXPECT_GE(d.final_model.rmse / d.noise_rms, DiagnoseOptions{}.far_above_noise) << d.verdict;
  EXPECT_NE(d.verdict.find("still unexplained: compression"), std::string::npos) << d.verdict;
}

}  // namespace
}  // namespace bondlab::diagnosis
