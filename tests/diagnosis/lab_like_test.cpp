// The diagnosis on lab-like data (calibration::lab_like_options): a defective specimen is named as an
// outlier and gives no missing effect; an envelope outside Eq. 1 is flagged with its pattern and no
// effect that leaves the flagged error in place is named; the verdict states the rmse change in
// the direction it went; three effects at once are all named.
#include <gtest/gtest.h>

#include <algorithm>

#include "bondlab/calibration/features.hpp"
#include "bondlab/calibration/outliers.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/diagnosis/diagnose.hpp"
#include "bondlab/diagnosis/diagnosis_json.hpp"

namespace bondlab::diagnosis {
namespace {

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;

const std::vector<std::string> kBuiltins{
    "shear_softening",         "crush_restiffening", "prepeak_nonlinearity",
    "normal_stiffening",       "residual_cohesion",  "tension_softening",
    "tensile_shear_weakening", "seating_slack",      "slip_weakening_friction"};

cal::Dataset lab_like(std::string_view kind, std::uint64_t seed) {
  auto options = cal::lab_like_options(kind, seed);
  options.samples_per_test = 150;  // small, so that the suite stays fast
  return cal::make_base_dataset(options);
}

DiagnoseOptions builtins_only() {
  DiagnoseOptions options;
  options.effects = kBuiltins;
  return options;
}

TEST(LabLikeGenerators, DefectAndEnvelopeAreWhatTheyClaim) {
  const auto defective = lab_like("defective-specimen", 3);
  const auto analysed = cal::analyse_dataset(defective);
  const auto a = defective.find("S4kN-a");
  const auto b = defective.find("S4kN-b");
  ASSERT_LT(b, defective.tests.size());
  EXPECT_LT(analysed[b].features.peak_force, 0.65 * analysed[a].features.peak_force);

  const auto envelope = lab_like("rising-falling-envelope", 3);
  const auto peaks = cal::analyse_dataset(envelope);
  const auto peak_of = [&](const char* id) { return peaks[envelope.find(id)].features.peak_force; };
  // 4.4 kN at 4 kN, back to R_s0 = 3.5 kN at 8 kN; 2 % specimen scatter.
  EXPECT_NEAR(peak_of("S4kN-a"), 4400.0, 0.08 * 4400.0);
  EXPECT_NEAR(peak_of("S8kN-a"), 3500.0, 0.08 * 3500.0);
  EXPECT_LT(peak_of("S8kN-a"), peak_of("S4kN-a"));
  EXPECT_THROW((void)cal::lab_like_options("no-such-kind"), std::invalid_argument);
}

TEST(Outliers, NoneInDataWithScatterOnly) {
  for (const std::uint64_t seed : {101u, 102u, 103u, 104u, 105u, 106u}) {
    for (const auto kind : {"specimen-scatter", "prepeak-scatter", "rising-falling-envelope"}) {
      const auto data = lab_like(kind, seed);
      const auto outliers = cal::find_outliers(data, cal::analyse_dataset(data));
      for (const auto& o : outliers) ADD_FAILURE() << kind << " seed " << seed << ": " << o.describe();
    }
  }
}

TEST(Outliers, TheDefectiveSpecimenIsFoundAmongTwoOrThreeReplicates) {
  for (const int replicates : {2, 3}) {
    auto options = cal::lab_like_options("defective-specimen", 8);
    options.samples_per_test = 150;
    options.replicates = replicates;
    const auto data = cal::make_base_dataset(options);
    const auto outliers = cal::find_outliers(data, cal::analyse_dataset(data));
    ASSERT_EQ(outliers.size(), 1u) << replicates << " replicates";
    EXPECT_EQ(outliers[0].test_id, "S4kN-b");
    EXPECT_EQ(outliers[0].feature, "peak");
    EXPECT_LT(outliers[0].deviation, -0.3);
    EXPECT_GE(std::fabs(outliers[0].robust_z), cal::kOutlierZ);
  }
}

TEST(LabLikeDiagnosis, DefectiveSpecimenGivesNoMissingEffectAndNamesTheOutlier) {
  for (const std::uint64_t seed : {3u, 4u}) {
    const auto d = diagnose(lab_like("defective-specimen", seed), builtins_only());
    ASSERT_EQ(d.outliers.size(), 1u) << d.verdict;
    EXPECT_EQ(d.outliers[0].test_id, "S4kN-b");
    EXPECT_TRUE(d.missing_effects.empty()) << d.verdict;
    EXPECT_NE(d.verdict.find("No missing effect"), std::string::npos) << d.verdict;
    EXPECT_NE(d.verdict.find("S4kN-b"), std::string::npos) << d.verdict;
    EXPECT_EQ(d.data.find("S4kN-b"), d.data.tests.size()) << "left out of the fit";
    const auto json = to_json(d);
    ASSERT_EQ(json["outlier_tests"].size(), 1u);
    EXPECT_EQ(json["outlier_tests"][0]["test_id"], "S4kN-b");
    EXPECT_EQ(json["verdict"]["outlier_tests"][0], "S4kN-b");
  }
}

TEST(LabLikeDiagnosis, EnvelopeOutsideEq1IsFlaggedWithItsPatternAndNoFalseEffect) {
  const auto d = diagnose(lab_like("rising-falling-envelope", 3), builtins_only());
  bool flagged_envelope = false;
  for (const auto& s : d.base.segments) {
    if (s.branch == bondlab::contactlaw::CurveBranch::envelope_peak && s.systematic) flagged_envelope = true;
  }
  EXPECT_TRUE(flagged_envelope) << d.verdict;
  bool falls_above = false;
  for (const auto& p : d.patterns) {
    if (p.find("the peak shear strength falls below the law above F_n =") != std::string::npos)
      falls_above = true;
  }
  EXPECT_TRUE(falls_above) << d.verdict;
  // Whatever is named must remove at least the stated share of the flagged error.
  for (const auto& step : d.steps) {
    if (!step.chosen) continue;
    const auto& c = step.candidates[*step.chosen];
    if (c.flagged_before > 0.0) {
      EXPECT_GE(1.0 - c.flagged_after / c.flagged_before, DiagnoseOptions{}.min_removed_share) << d.verdict;
    }
  }
  EXPECT_TRUE(d.outliers.empty()) << d.verdict;
}

TEST(LabLikeDiagnosis, PrepeakNonlinearityUnderScatterIsNamedAndTheRmseChangeIsStatedHonestly) {
  const auto d = diagnose(lab_like("prepeak-scatter", 3), builtins_only());
  ASSERT_FALSE(d.missing_effects.empty()) << d.verdict;
  EXPECT_EQ(d.missing_effects.front(), "prepeak_nonlinearity") << d.verdict;
  const bool fell = d.final_model.rmse < d.base.rmse;
  EXPECT_NE(d.verdict.find(fell ? "rmse falls from" : "rmse rises from"), std::string::npos) << d.verdict;
  EXPECT_EQ(d.verdict.find(fell ? "rmse rises from" : "rmse falls from"), std::string::npos) << d.verdict;
}

// Softening, crushing with re-stiffening and a residual cohesion at once: all three named. The
// cohesion, partly taken up by μ, leaves no flagged segment of its own once the other two are in;
// the search goes on and names it on the evidence (the residual plateau at F_n = 0 then fits).
TEST(LabLikeDiagnosis, ThreeEffectsAreAllFound) {
  const auto d = diagnose(lab_like("three-effects", 3), builtins_only());
  for (const char* name : {"shear_softening", "crush_restiffening", "residual_cohesion"}) {
    EXPECT_NE(std::find(d.missing_effects.begin(), d.missing_effects.end(), name), d.missing_effects.end())
        << name << ": " << d.verdict;
  }
  EXPECT_EQ(d.missing_effects.size(), 3u) << d.verdict;
  EXPECT_LT(d.final_model.rmse_in_noise, 1.5) << d.verdict;
}

}  // namespace
}  // namespace bondlab::diagnosis
