// The diagnosis on data made with known effects: each library effect is found first, two effects
// are both found, noise and specimen scatter alone give no effect, and an effect that is in no
// library is reported as unexplained in the right segments — then found once it is registered
// (examples/effects/residual_hardening.cpp is compiled into this test, as a user's effect would be).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/diagnosis/diagnose.hpp"

namespace bondlab::diagnosis {
namespace {

namespace cl = bondlab::contactlaw;
namespace cal = bondlab::calibration;

const std::vector<std::string> kBuiltins{
    "shear_softening",         "crush_restiffening", "prepeak_nonlinearity",
    "normal_stiffening",       "residual_cohesion",  "tension_softening",
    "tensile_shear_weakening", "seating_slack",      "slip_weakening_friction"};

cal::Dataset make_data(std::vector<cl::ActiveEffect> effects, std::uint64_t seed,
                       std::vector<double> shear_normal_forces = {}) {
  cal::SyntheticOptions options;
  options.samples_per_test = 150;  // small, so that the suite stays fast
  options.replicates = 2;
  options.seed = seed;
  options.effects = std::move(effects);
  options.shear_normal_forces = std::move(shear_normal_forces);
  return cal::make_base_dataset(options);
}

// Parameters drawn log-uniformly between the typical value and 2.5 times it, inside the bounds.
cl::ActiveEffect drawn(const std::string& name, std::uint64_t seed) {
  const auto* effect = cl::EffectRegistry::instance().find(name);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  cl::ActiveEffect active{effect, {}};
  for (const auto& p : effect->parameters()) {
    const double v = p.typical * std::pow(2.5, unit(rng));
    active.values.push_back(std::clamp(v, p.lower, p.upper));
  }
  return active;
}

DiagnoseOptions builtins_only() {
  DiagnoseOptions options;
  options.effects = kBuiltins;
  return options;
}

class EachEffect : public ::testing::TestWithParam<std::string> {};

TEST_P(EachEffect, IsDiagnosedFirst) {
  const std::string name = GetParam();
  for (const std::uint64_t seed : {21u, 22u}) {
    const auto data = make_data({drawn(name, seed)}, seed);
    const auto d = diagnose(data, builtins_only());
    ASSERT_FALSE(d.missing_effects.empty()) << name << " seed " << seed << "\n" << d.verdict;
    EXPECT_EQ(d.missing_effects.front(), name) << d.verdict;
    EXPECT_LT(d.final_model.rmse, d.base.rmse) << name;
  }
}

// Every built-in effect but tensile_shear_weakening, which needs shear tests under tension (below).
INSTANTIATE_TEST_SUITE_P(Library, EachEffect,
                         ::testing::Values("shear_softening", "crush_restiffening", "prepeak_nonlinearity",
                                           "tension_softening", "slip_weakening_friction",
                                           "normal_stiffening", "residual_cohesion", "seating_slack"));

// The weaker shear peak under tension shows only in shear tests under a held tension, which the
// paper's suite does not have: this dataset adds two.
TEST(Diagnose, TensileShearWeakeningWithShearTestsUnderTension) {
  for (const std::uint64_t seed : {21u, 22u}) {
    const auto data = make_data({drawn("tensile_shear_weakening", seed)}, seed,
                                {-1500.0, -1000.0, 0.0, 2000.0, 4000.0, 8000.0});
    const auto d = diagnose(data, builtins_only());
    ASSERT_FALSE(d.missing_effects.empty()) << d.verdict;
    EXPECT_EQ(d.missing_effects.front(), "tensile_shear_weakening") << d.verdict;
  }
}

TEST(Diagnose, TwoEffectsAreBothFound) {
  const auto data = make_data({drawn("shear_softening", 5), drawn("crush_restiffening", 6)}, 7);
  const auto d = diagnose(data, builtins_only());
  ASSERT_GE(d.missing_effects.size(), 2u) << d.verdict;
  EXPECT_EQ(d.missing_effects[0], "shear_softening");
  EXPECT_EQ(d.missing_effects[1], "crush_restiffening");
}

class NoiseOnly : public ::testing::TestWithParam<int> {};

// Five seeds per case, four cases: 20 datasets with noise and specimen scatter only. An effect
// reported on any of them is a false positive; the issue allows 5 % (one in 20), and each case of
// five may hold at most that one.
TEST_P(NoiseOnly, GivesNoEffect) {
  int false_positives = 0;
  for (int k = 0; k < 5; ++k) {
    const auto seed = static_cast<std::uint64_t>(100 + 5 * GetParam() + k);
    const auto d = diagnose(make_data({}, seed), builtins_only());
    EXPECT_TRUE(d.outliers.empty()) << "seed " << seed << ": " << d.verdict;
    for (const auto& s : d.base.segments) {
      EXPECT_FALSE(s.branch == cl::CurveBranch::envelope_peak && s.systematic) << "seed " << seed << ": " << describe(s);
    }
    if (!d.missing_effects.empty()) {
      ++false_positives;
      ADD_FAILURE() << "seed " << seed << ": " << d.verdict;
    }
  }
  EXPECT_EQ(false_positives, 0);
}
INSTANTIATE_TEST_SUITE_P(Seeds, NoiseOnly, ::testing::Values(0, 1, 2, 3));

TEST(Diagnose, AnEffectInNoLibraryIsUnexplainedThenFoundOnceRegistered) {
  const auto* hardening = cl::EffectRegistry::instance().find("residual_hardening");
  ASSERT_NE(hardening, nullptr) << "examples/effects/residual_hardening.cpp is compiled into this test";
  const auto data = make_data({{hardening, {3.0}}}, 31);

  const auto without = diagnose(data, builtins_only());
  EXPECT_TRUE(without.missing_effects.empty()) << without.verdict;
  ASSERT_FALSE(without.unexplained.empty()) << without.verdict;
  int residual_segments = 0;
  for (const auto& s : without.unexplained) {
    EXPECT_EQ(s.test_type, cl::TestType::shear) << describe(s);
    if (s.branch == cl::CurveBranch::residual) ++residual_segments;
  }
  EXPECT_GE(residual_segments, 3) << without.verdict;
  EXPECT_NE(without.verdict.find("No candidate explains"), std::string::npos) << without.verdict;

  DiagnoseOptions all;  // every registered effect, the example included
  const auto with = diagnose(data, all);
  ASSERT_FALSE(with.missing_effects.empty()) << with.verdict;
  EXPECT_EQ(with.missing_effects.front(), "residual_hardening") << with.verdict;
  // The flagged residual segments' error falls to the level of noise and scatter.
  for (const auto& s : with.final_model.segments) {
    if (s.branch == cl::CurveBranch::residual && s.test_type == cl::TestType::shear && s.normal_force > 0.0) {
      EXPECT_FALSE(s.systematic) << describe(s);
    }
  }
}

// The same laws logged four times as densely: the dense tests are thinned to the resolution of the
// ordinary ones before anything is compared, so the verdict is theirs — no effect on the base law
// (a sample count 4x larger once made every criterion 4x more confident), the effect where there is
// one. The comparison resolution is lowered to the ordinary tests' 150 samples to keep this fast.
TEST(Diagnose, ADenselyLoggedDatasetGetsTheVerdictOfAnOrdinaryOne) {
  auto options = builtins_only();
  options.comparison_samples_per_test = 150;
  const std::vector<std::vector<cl::ActiveEffect>> laws{{}, {drawn("shear_softening", 5)}};
  for (const auto& effects : laws) {
    cal::SyntheticOptions synthetic;
    synthetic.replicates = 2;
    synthetic.seed = 41;
    synthetic.effects = effects;
    synthetic.samples_per_test = 150;
    const auto ordinary = diagnose(cal::make_base_dataset(synthetic), options);
    synthetic.samples_per_test = 600;
    const auto dense_data = cal::make_base_dataset(synthetic);
    const auto dense = diagnose(dense_data, options);
    EXPECT_EQ(ordinary.stride, 1u);
    EXPECT_EQ(dense.stride, 4u);
    EXPECT_EQ(dense.samples_measured, dense_data.sample_count());
    EXPECT_LT(dense.samples_compared, dense.samples_measured / 3);
    EXPECT_EQ(dense.missing_effects, ordinary.missing_effects)
        << "dense: " << dense.verdict << "\nordinary: " << ordinary.verdict;
    const std::vector<std::string> expected =
        effects.empty() ? std::vector<std::string>{} : std::vector<std::string>{"shear_softening"};
    EXPECT_EQ(dense.missing_effects, expected) << dense.verdict;
    EXPECT_EQ(dense.outliers.size(), ordinary.outliers.size());
  }
}

// Data made with bond_rolling (synth --kind shear-torsion: the suite plus torsion and shear-torsion
// tests), diagnosed from the base law: the moment curves are segmented like the others (a brittle
// drop: pre-peak, peak, residual), flagged, and bond_rolling — among candidates that act in the
// other directions and rolling_friction — is named, and it alone.
TEST(Diagnose, BondRollingIsNamedOnShearTorsionData) {
  auto made = cal::lab_like_options("shear-torsion", 31);
  made.samples_per_test = 100;
  const auto data = cal::make_base_dataset(made);
  DiagnoseOptions options;
  options.effects = {"shear_softening", "prepeak_nonlinearity", "residual_cohesion", "rolling_friction",
                     "bond_rolling"};
  const auto d = diagnose(data, options);
  std::set<std::string> torsion_branches;
  bool torsion_flagged = false;
  for (const auto& s : d.base.segments) {
    if (s.test_type != cl::TestType::torsion) continue;
    EXPECT_TRUE(s.moment);
    torsion_branches.insert(std::string(cl::to_string(s.branch)));
    torsion_flagged = torsion_flagged || s.systematic;
  }
  for (const char* branch : {"pre_peak", "peak", "residual"})
    EXPECT_TRUE(torsion_branches.count(branch)) << branch;
  EXPECT_TRUE(torsion_flagged) << d.verdict;
  ASSERT_FALSE(d.missing_effects.empty()) << d.verdict;
  EXPECT_EQ(d.missing_effects, std::vector<std::string>{"bond_rolling"}) << d.verdict;
  for (const auto& s : d.unexplained) EXPECT_NE(s.test_type, cl::TestType::torsion) << describe(s);
}

// The rotation effects compete where rotation tests could tell them from the base law, and only there.
TEST(Diagnose, RotationEffectsAreCandidatesOnRotationDataOnly) {
  auto made = cal::lab_like_options("shear-torsion", 31);
  made.samples_per_test = 20;
  const auto with_rotation = cal::make_base_dataset(made);
  const auto without = make_data({}, 1);
  const auto names = [](const std::vector<const cl::Effect*>& pool) {
    std::set<std::string> out;
    for (const auto* e : pool) out.insert(std::string(e->name()));
    return out;
  };
  const auto rotating = names(candidate_effects({}, with_rotation));
  const auto plain = names(candidate_effects({}, without));
  for (const char* name : {"bond_rolling", "rolling_friction"}) {
    EXPECT_TRUE(rotating.count(name)) << name;
    EXPECT_FALSE(plain.count(name)) << name;
  }
  EXPECT_EQ(rotating.size(), plain.size() + 2);
  EXPECT_FALSE(rotating.count("strength_scatter"));
}

TEST(Diagnose, UnknownEffectNameIsRefused) {
  DiagnoseOptions options;
  options.effects = {"no_such_effect"};
  EXPECT_THROW((void)diagnose(make_data({}, 1), options), std::invalid_argument);
}

}  // namespace
}  // namespace bondlab::diagnosis
