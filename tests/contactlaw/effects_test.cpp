#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::contactlaw {
namespace {

ActiveEffect at(std::string_view name, std::vector<double> values) {
  const Effect* effect = EffectRegistry::instance().find(name);
  EXPECT_NE(effect, nullptr) << name;
  return {effect, std::move(values)};
}

ActiveEffect at_zero(const Effect* effect) {
  ActiveEffect a{effect, {}};
  for (const auto& p : effect->parameters()) a.values.push_back(p.zero);
  return a;
}

ActiveEffect at_typical(const Effect* effect) {
  ActiveEffect a{effect, {}};
  for (const auto& p : effect->parameters()) a.values.push_back(p.typical);
  return a;
}

std::vector<RodTestSpec> suite_with_tension_shear() {
  auto suite = paper_suite(paper_rod(), 397);
  suite.push_back({"S-1", TestType::shear, -1000.0, suite.back().max_displacement, suite.back().increment});
  return suite;
}

double max_difference(const RodCurve& a, const RodCurve& b) {
  EXPECT_EQ(a.force.size(), b.force.size());
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.force.size(), b.force.size()); ++i)
    d = std::fmax(d, std::fabs(a.force[i] - b.force[i]));
  return d;
}

TEST(Effects, RegistryHasAtLeastSixDescribedEffects) {
  const auto all = EffectRegistry::instance().all();
  ASSERT_GE(all.size(), 6u);
  for (const auto* name : {"shear_softening", "crush_restiffening", "prepeak_nonlinearity"}) {
    EXPECT_NE(EffectRegistry::instance().find(name), nullptr) << name;
  }
  for (const auto* e : all) {
    EXPECT_FALSE(e->description().empty()) << e->name();
    EXPECT_FALSE(e->parameters().empty()) << e->name();
    EXPECT_FALSE(e->acts_on().empty()) << e->name();
  }
}

TEST(Effects, ExtendedLawWithoutEffectsIsTheBaseLaw) {
  // One state machine: the rod curves are the same numbers, not merely close ones.
  const BondLaw base(paper_rod());
  const ExtendedLaw extended(paper_rod(), {});
  for (const auto& spec : suite_with_tension_shear()) {
    const auto a = run_rod_test(base, spec);
    const auto b = run_rod_test(extended, spec);
    EXPECT_EQ(a.curve.displacement, b.curve.displacement) << spec.test_id;
    EXPECT_EQ(a.curve.force, b.curve.force) << spec.test_id;
  }
}

TEST(Effects, EveryEffectAtItsZeroValueIsTheBaseLaw) {
  const BondLaw base(paper_rod());
  for (const auto* effect : EffectRegistry::instance().all()) {
    const ExtendedLaw extended(paper_rod(), {at_zero(effect)});
    for (const auto& spec : suite_with_tension_shear()) {
      EXPECT_EQ(run_rod_test(base, spec).curve.force, run_rod_test(extended, spec).curve.force)
          << effect->name() << " " << spec.test_id;
    }
  }
}

// The rotation tests as paths under a held 4 kN: torsion of the bond, and shear to beyond the
// peak then torsion of the broken contact; the largest change of the moment between two laws.
double largest_moment_change(const BondLaw& base, const ExtendedLaw& extended) {
  const std::string head =
      "format = \"bondlab-path/1\"\n[[segment]]\nsteps = 1\nnormal = { force = \"4kN\" }\n[[segment]]\nsteps "
      "= 300\n"
      "normal = { force = \"4kN\" }\n";
  const std::vector<std::string> paths{
      head + "rotation = { displacement = \"0.01rad\" }\n",
      head +
          "shear = { displacement = \"0.3mm\" }\n[[segment]]\nsteps = 300\nnormal = { force = \"4kN\" }\n"
          "rotation = { displacement = \"0.01rad\" }\n"};
  double change = 0.0;
  for (const auto& text : paths) {
    const auto path = parse_path(text, "path.toml");
    const auto a = run_path(base, path), b = run_path(extended, path);
    for (std::size_t k = 0; k < std::min(a.samples.size(), b.samples.size()); ++k)
      change = std::fmax(change, std::fabs(a.samples[k].moment - b.samples[k].moment));
  }
  return change;
}

// A scatter of the bond strength leaves the nominal specimen (identity 0, every rod test's default)
// alone and changes the others: the largest force change over specimens 1 to 5, in tension (an
// opening of 0.1 mm) and in shear under a held 4 kN.
double largest_force_change_over_specimens(const BondLaw& base, const ExtendedLaw& extended, TestType type) {
  const std::string text =
      type == TestType::tension
          ? "format = \"bondlab-path/1\"\n[[segment]]\nsteps = 400\nnormal = { displacement = \"-0.1mm\" }\n"
          : "format = \"bondlab-path/1\"\n[[segment]]\nsteps = 1\nnormal = { force = \"4kN\" }\n[[segment]]\n"
            "steps = 500\nnormal = { force = \"4kN\" }\nshear = { displacement = \"0.3mm\" }\n";
  auto path = parse_path(text, "path.toml");
  double change = 0.0;
  for (std::uint64_t specimen = 1; specimen <= 5; ++specimen) {
    path.specimen = specimen;
    const auto a = run_path(base, path), b = run_path(extended, path);
    for (std::size_t k = 0; k < std::min(a.samples.size(), b.samples.size()); ++k) {
      change = std::fmax(change, std::fabs(a.samples[k].f_n - b.samples[k].f_n));
      change = std::fmax(change, std::fabs(a.samples[k].f_s - b.samples[k].f_s));
    }
  }
  return change;
}

TEST(Effects, EveryEffectAtItsTypicalValueChangesTheTestsItActsOn) {
  const BondLaw base(paper_rod());
  for (const auto* effect : EffectRegistry::instance().all()) {
    const ExtendedLaw extended(paper_rod(), {at_typical(effect)});
    for (const auto& segment : effect->acts_on()) {
      if (effect->scales_strength()) {
        EXPECT_GT(largest_force_change_over_specimens(base, extended, segment.test), 20.0)
            << effect->name() << " [N] on " << to_string(segment.test) << " specimens 1-5";
        continue;
      }
      if (has_rotation(segment.test)) {
        EXPECT_GT(largest_moment_change(base, extended), 0.1)
            << effect->name() << " [N*m] on the torsion paths";
        continue;
      }
      double change = 0.0;
      for (const auto& spec : suite_with_tension_shear()) {
        if (spec.type != segment.test) continue;
        change = std::fmax(
            change, max_difference(run_rod_test(base, spec).curve, run_rod_test(extended, spec).curve));
      }
      EXPECT_GT(change, 20.0) << effect->name() << " on " << to_string(segment.test) << " "
                              << to_string(segment.branch);
    }
  }
}

TEST(Effects, ShearSofteningIsLinearFromPeakToResidual) {
  const double delta = 4e-5;
  const ExtendedLaw law(paper_rod(), {at("shear_softening", {delta})});
  const auto run = run_rod_test(law, {"S", TestType::shear, 4000.0, 0.4e-3, 1e-7});
  const double peak = peak_shear_strength(paper_rod(), 4000.0);
  const double residual = 800.0;
  const double u_peak = peak / 6e7;
  for (std::size_t i = 0; i < run.curve.force.size(); ++i) {
    const double u = run.curve.displacement[i];
    if (u > u_peak + 1e-9 && u < u_peak + delta - 1e-9) {
      EXPECT_NEAR(run.curve.force[i], peak - (peak - residual) * (u - u_peak) / delta, 1.0) << u;
    }
    if (u > u_peak + delta + 1e-9) {
      EXPECT_NEAR(run.curve.force[i], residual, 1e-6);
    }
  }
  // At F_n = 0 the drop stays abrupt, as the paper observed.
  const auto at_zero_fn = run_rod_test(law, {"S0", TestType::shear, 0.0, 0.2e-3, 1e-7});
  EXPECT_EQ(at_zero_fn.curve.force.back(), 0.0);
  const auto& f = at_zero_fn.curve.force;
  const auto peak_it = std::max_element(f.begin(), f.end());
  EXPECT_EQ(*(peak_it + 1), 0.0);
}

TEST(Effects, CrushRestiffeningDropsThenRecoversTheStiffness) {
  const ExtendedLaw law(paper_rod(), {at("crush_restiffening", {0.7, 1e-4})});
  const auto& p = law.parameters();
  auto s = law.initial_state();
  (void)law.update(s, p.R_cb / p.k_c + 1e-9, 0.0);
  ASSERT_EQ(s.status, BondStatus::crushed);
  const double f0 = law.update(s, 0.0, 0.0).f_n;
  const double f1 = law.update(s, 5e-5, 0.0).f_n;
  EXPECT_NEAR((f1 - f0) / 5e-5, 0.3 * p.k_c, 1e-3 * p.k_c);  // softened
  const double f2 = law.update(s, 1e-4, 0.0).f_n;            // past delta_r
  const double f3 = law.update(s, 5e-5, 0.0).f_n;
  EXPECT_NEAR((f3 - f2) / 5e-5, p.k_c, 1e-3 * p.k_c);  // re-stiffened
}

TEST(Effects, SeatingSlackShiftsEveryPeakByU0) {
  const double u0 = 1e-5;
  const ExtendedLaw law(paper_rod(), {at("seating_slack", {u0})});
  const BondLaw base(paper_rod());
  for (const auto& spec : paper_suite(paper_rod(), 2000)) {
    const auto a = summarize(run_rod_test(base, spec));
    const auto b = summarize(run_rod_test(law, spec));
    EXPECT_NEAR(b.peak_force, a.peak_force, 1e-6 * a.peak_force) << spec.test_id;
    EXPECT_NEAR(b.peak_displacement - a.peak_displacement, u0, 1e-9) << spec.test_id;
  }
}

TEST(Effects, StrengthEffects) {
  const auto p = paper_rod();
  const ExtendedLaw cohesion(p, {at("residual_cohesion", {300.0})});
  EXPECT_DOUBLE_EQ(cohesion.residual_strength(4000.0, 0.0), 0.2 * 4000.0 + 300.0);
  EXPECT_DOUBLE_EQ(cohesion.residual_strength(0.0, 0.0), 0.0);
  const ExtendedLaw weakening(p, {at("tensile_shear_weakening", {1.0})});
  EXPECT_NEAR(weakening.peak_strength(-1050.0), 0.5 * p.R_s0, 1e-9);
  EXPECT_DOUBLE_EQ(weakening.peak_strength(2000.0), peak_shear_strength(p, 2000.0));
  const ExtendedLaw friction(p, {at("slip_weakening_friction", {0.5, 1e-4})});
  EXPECT_NEAR(friction.residual_strength(4000.0, 1.0), 400.0, 1e-6);
  EXPECT_NEAR(friction.residual_strength(4000.0, 1e-4), 800.0 * (1.0 - 0.5 * (1.0 - std::exp(-1.0))), 1e-9);
}

TEST(Effects, TensionSofteningCarriesTensionPastThePeak) {
  const ExtendedLaw law(paper_rod(), {at("tension_softening", {2e-5})});
  const auto& p = law.parameters();
  auto s = law.initial_state();
  (void)law.update(s, -p.R_tb / p.k_t - 1e-12, 0.0);
  ASSERT_EQ(s.status, BondStatus::broken_tension);
  EXPECT_NEAR(law.update(s, -1e-5, 0.0).f_n, -0.5 * p.R_tb, 1e-3);
  EXPECT_EQ(law.update(s, -2e-5, 0.0).f_n, 0.0);
}

TEST(Effects, NormalStiffeningScalesTheShearSlope) {
  const ExtendedLaw law(paper_rod(), {at("normal_stiffening", {0.5})});
  const auto s = summarize(run_rod_test(law, {"S", TestType::shear, 4200.0, 0.3e-3, 1e-7}));
  EXPECT_NEAR(s.stiffness, 6e7 * (1.0 + 0.5 * 2.0), 1e-3 * 6e7);
}

TEST(Effects, PrepeakNonlinearityKeepsThePeakAndBendsTheBranch) {
  const ExtendedLaw law(paper_rod(), {at("prepeak_nonlinearity", {0.2, 0.0})});
  const auto run = run_rod_test(law, {"S", TestType::shear, 4000.0, 0.3e-3, 1e-7});
  const auto s = summarize(run);
  const double peak = peak_shear_strength(paper_rod(), 4000.0);
  EXPECT_NEAR(s.peak_force, peak, 1e-6 * peak);
  // At half the linear peak displacement the force is below the linear one by beta/2 of it.
  std::vector<double> u{0.5 * peak / 6e7};
  const double f = simulate_curve(law, TestType::shear, 4000.0, u)[0];
  EXPECT_NEAR(f, 0.5 * peak * (1.0 - 0.2 * 0.5), 1e-6);
}

TEST(Effects, BoundsAreEnforced) {
  EXPECT_THROW(ExtendedLaw(paper_rod(), {at("shear_softening", {-1.0})}), std::invalid_argument);
  EXPECT_THROW(ExtendedLaw(paper_rod(), {at("shear_softening", {1.0, 2.0})}), std::invalid_argument);
}

TEST(Effects, LawFileTableLooksEffectsUp) {
  const auto effects =
      effects_from({{"shear_softening", {{"delta_soft", 2e-5}}}, {"crush_restiffening", {}}}, "law.toml");
  ASSERT_EQ(effects.size(), 2u);
  const auto table = effects_table(effects);
  EXPECT_EQ(table.at("shear_softening").at("delta_soft"), 2e-5);
  EXPECT_EQ(table.at("crush_restiffening").at("drop"), 0.0);
  EXPECT_THROW((void)effects_from({{"no_such_effect", {}}}, "law.toml"), InputError);
  EXPECT_THROW((void)effects_from({{"shear_softening", {{"delta", 1.0}}}}, "law.toml"), InputError);
  EXPECT_THROW((void)effects_from({{"shear_softening", {{"delta_soft", 1.0}}}}, "law.toml"), InputError);
}

// An effect whose name and parameter table the test chooses.
class Configurable final : public Effect {
 public:
  Configurable(const std::string& name, const std::vector<EffectParameter>& parameters)
      : Effect(name, "a test effect") {
    for (const auto& p : parameters) (void)parameter(p);
  }
};

// A registered effect seen through a wrapper that overrides every hook and forwards it, built by
// hand (not by make_effect): the list calls it at every hook, as it would an effect it knows
// nothing about.
class EveryHook final : public Effect {
 public:
  explicit EveryHook(const Effect& inner)
      : Effect(std::string(inner.name()) + "_every_hook", "forwarding"), inner_(inner) {
    for (const auto& p : inner.parameters()) (void)parameter(p);
    for (const auto& h : inner.history_variables()) (void)history(h);
    if (inner.uses_rotation()) uses_rotation_direction();
    if (inner.scales_strength()) scales_bond_strength();
  }
  std::string check(const EffectValues& v) const override { return inner_.check(v); }
  double elastic_normal(const ElasticNormal& at, const Own& o) const override {
    return inner_.elastic_normal(at, o);
  }
  double elastic_shear(const ElasticShear& at, const Own& o) const override {
    return inner_.elastic_shear(at, o);
  }
  double peak_shear(const PeakShear& at, const Own& o) const override { return inner_.peak_shear(at, o); }
  double residual_shear(const ResidualShear& at, const Own& o) const override {
    return inner_.residual_shear(at, o);
  }
  double post_peak_shear(const PostPeakShear& at, const Own& o) const override {
    return inner_.post_peak_shear(at, o);
  }
  double post_crush_normal(const PostCrushNormal& at, const Own& o) const override {
    return inner_.post_crush_normal(at, o);
  }
  double post_break_tension(const PostBreakTension& at, const Own& o) const override {
    return inner_.post_break_tension(at, o);
  }
  double rolling_stiffness(const Rolling& at, const Own& o) const override {
    return inner_.rolling_stiffness(at, o);
  }
  double peak_moment(const Rolling& at, const Own& o) const override { return inner_.peak_moment(at, o); }
  double rolling_limit(const Rolling& at, const Own& o) const override { return inner_.rolling_limit(at, o); }
  double strength_factor(const Own& o) const override { return inner_.strength_factor(o); }
  void on_bond_formed(const BondFormation& at, const OwnMutable& o) const override {
    inner_.on_bond_formed(at, o);
  }
  void after_increment(const Increment& at, const OwnMutable& o) const override {
    inner_.after_increment(at, o);
  }

 private:
  const Effect& inner_;
};

TEST(Effects, MakeEffectKnowsTheHooksAnEffectOverrides) {
  const auto& registry = EffectRegistry::instance();
  const Effect* softening = registry.find("shear_softening");
  ASSERT_NE(softening, nullptr);
  EXPECT_TRUE(softening->overrides(ForceHook::post_peak_shear));
  EXPECT_FALSE(softening->overrides(ForceHook::peak_shear));
  EXPECT_FALSE(softening->overrides(ForceHook::elastic_normal));
  const Effect* prepeak = registry.find("prepeak_nonlinearity");
  ASSERT_NE(prepeak, nullptr);
  EXPECT_TRUE(prepeak->overrides(ForceHook::elastic_shear));
  EXPECT_FALSE(prepeak->overrides(ForceHook::post_peak_shear));
  // An effect made by hand is taken to override every hook.
  const EveryHook by_hand(*softening);
  for (std::size_t h = 0; h < kForceHookCount; ++h) EXPECT_TRUE(by_hand.overrides(static_cast<ForceHook>(h)));
  const auto made = make_effect<Configurable>("plain", std::vector<EffectParameter>{});
  for (std::size_t h = 0; h < kForceHookCount; ++h) EXPECT_FALSE(made->overrides(static_cast<ForceHook>(h)));
}

// Calling a hook only on the effects that override it is exact: every registered effect, alone and
// all force effects together, gives the same curves, bit for bit, as the same effects called at
// every hook.
TEST(Effects, HooksCalledOnlyWhereOverriddenGiveTheSameCurves) {
  std::vector<std::unique_ptr<EveryHook>> wrappers;
  std::vector<ActiveEffect> together, together_everywhere;
  const auto compare = [](const std::vector<ActiveEffect>& known, const std::vector<ActiveEffect>& everywhere,
                          const std::string& what) {
    const ExtendedLaw fast(paper_rod(), known);
    const ExtendedLaw slow(paper_rod(), everywhere);
    for (const auto& spec : suite_with_tension_shear()) {
      const auto a = run_rod_test(fast, spec).curve;
      const auto b = run_rod_test(slow, spec).curve;
      EXPECT_EQ(a.force, b.force) << what << " on " << spec.test_id;
      EXPECT_EQ(a.displacement, b.displacement) << what << " on " << spec.test_id;
    }
  };
  for (const auto* effect : EffectRegistry::instance().all()) {
    wrappers.push_back(std::make_unique<EveryHook>(*effect));
    const auto known = at_typical(effect);
    const ActiveEffect everywhere{wrappers.back().get(), known.values};
    compare({known}, {everywhere}, std::string(effect->name()));
    if (!effect->uses_rotation() && !effect->scales_strength() &&
        (effect->name() == "shear_softening" || effect->name() == "prepeak_nonlinearity" ||
         effect->name() == "slip_weakening_friction" || effect->name() == "crush_restiffening")) {
      together.push_back(known);
      together_everywhere.push_back(everywhere);
    }
  }
  ASSERT_EQ(together.size(), 4u);
  compare(together, together_everywhere, "four effects together");
}

// bond_rolling's floor of the peak moment (M_b0, which spares the law both power laws while an
// intact bond is far from the ellipse) gives the bits of the exact test: the same effect through
// a wrapper that has no floor of its own (the default floor is the peak moment itself), on
// torsion under compression and under tension, shear then torsion, and with scattered strengths
// (specimens 0-2), each path breaking the bond on the ellipse.
TEST(Effects, BondRollingsFloorOfThePeakMomentGivesTheExactTestsBits) {
  const auto* rolling = EffectRegistry::instance().find("bond_rolling");
  const auto* scatter = EffectRegistry::instance().find("strength_scatter");
  ASSERT_NE(rolling, nullptr);
  ASSERT_NE(scatter, nullptr);
  const EveryHook exact(*rolling);
  const ActiveEffect known = at_typical(rolling);
  const ActiveEffect without_floor{&exact, known.values};
  const auto path_text = [](const std::string& force, const std::string& first) {
    return "format = \"bondlab-path/1\"\n[[segment]]\nsteps = 1\nnormal = { force = \"" + force +
           "\" }\n[[segment]]\nsteps = 400\nnormal = { force = \"" + force + "\" }\n" + first;
  };
  const std::vector<std::string> paths{
      path_text("4kN", "rotation = { displacement = \"0.01rad\" }\n"),
      path_text("-100N", "rotation = { displacement = \"0.01rad\" }\n"),
      path_text("4kN", "shear = { displacement = \"0.05mm\" }\nrotation = { displacement = \"0.01rad\" }\n")};
  for (const bool scattered : {false, true}) {
    std::vector<ActiveEffect> fast{known}, slow{without_floor};
    if (scattered) {
      fast.push_back(at_typical(scatter));
      slow.push_back(at_typical(scatter));
    }
    const ExtendedLaw with_floor(paper_rod(), fast), exact_law(paper_rod(), slow);
    for (std::size_t n = 0; n < paths.size(); ++n) {
      auto path = parse_path(paths[n], "path.toml");
      for (std::uint64_t specimen = 0; specimen <= (scattered ? 2u : 0u); ++specimen) {
        path.specimen = specimen;
        const auto a = run_path(with_floor, path), b = run_path(exact_law, path);
        ASSERT_EQ(a.samples.size(), b.samples.size());
        double largest = 0.0;
        for (std::size_t k = 0; k < a.samples.size(); ++k) {
          EXPECT_EQ(a.samples[k].f_n, b.samples[k].f_n) << "path " << n << " sample " << k;
          EXPECT_EQ(a.samples[k].f_s, b.samples[k].f_s) << "path " << n << " sample " << k;
          EXPECT_EQ(a.samples[k].moment, b.samples[k].moment) << "path " << n << " sample " << k;
          largest = std::fmax(largest, std::fabs(a.samples[k].moment));
        }
        // The bond held a moment and lost it: the path crossed the ellipse (under tension the test
        // ends there, since a contact without bond holds no tension; M_b0 = 5 N·m times the factor).
        EXPECT_GT(largest, 1.0) << "path " << n;
        if (n == 1) {
          EXPECT_LT(a.samples.size(), 401u) << "the bond broke in tension";
        } else {
          EXPECT_LT(std::fabs(a.samples.back().moment), 0.5 * largest) << "path " << n;
        }
      }
    }
  }
}

TEST(Effects, RegistryRefusesDuplicatesAndBadTables) {
  class Twin final : public Effect {
   public:
    Twin() : Effect("shear_softening", "a twin") {}
  };
  EXPECT_THROW(EffectRegistry::instance().add(std::make_unique<const Twin>()), std::invalid_argument);
  // Tables that cannot make a usable effect: each refused, naming what is wrong.
  class Declares final : public Effect {
   public:
    explicit Declares(int what) : Effect("declares_badly_" + std::to_string(what), "a bad table") {
      switch (what) {
        case 0: (void)parameter({"x", "", 0.0, 1.0, 2.0, 0.5, "zero outside its bounds"}); break;
        case 1:
          (void)parameter({"x", "", 0.0, 1.0, 0.0, 0.5, "one"}),
              (void)parameter({"x", "", 0.0, 1.0, 0.0, 0.5, "twice"});
          break;
        case 2: (void)parameter({"x.y", "", 0.0, 1.0, 0.0, 0.5, "a dot in the name"}); break;
        case 3:
          (void)parameter({"pick", "", 0.0, 2.0, 0.0, 0.0, "bounds not the choices", {"a", "b"}});
          break;
        case 4: (void)history({"h", "", std::nan(""), "no initial value"}); break;
        default:
          for (int k = 0; k < 9; ++k) (void)history({"h" + std::to_string(k), "", 0.0, "too many"});
      }
    }
  };
  const std::vector<std::string> reasons{"outside its bounds", "declared twice", "dots", "choices",
                                         "initial value",      "a contact holds"};
  for (int what = 0; what < 6; ++what) {
    try {
      EffectRegistry::instance().add(std::make_unique<const Declares>(what));
      ADD_FAILURE() << "table " << what << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(reasons[what]), std::string::npos) << e.what();
    }
  }
}

TEST(Effects, StrengthScatterLeavesTheNominalSpecimenAlone) {
  // Identity 0 is the law's mean specimen: calibrate writes the measured scatter into the law, and
  // a rod test of that law must still be the fitted curve.
  const BondLaw base(paper_rod());
  const auto* scatter = EffectRegistry::instance().find("strength_scatter");
  ASSERT_NE(scatter, nullptr);
  const ExtendedLaw extended(paper_rod(), {at_typical(scatter)});
  for (const auto& spec : suite_with_tension_shear())
    EXPECT_EQ(run_rod_test(base, spec).curve.force, run_rod_test(extended, spec).curve.force) << spec.test_id;
}

TEST(Effects, RegistryRefusesBadNamesNullEffectsAndBadBoundsAndAddsNothing) {
  auto& registry = EffectRegistry::instance();
  const auto before = registry.names();
  const auto refused = [&](std::unique_ptr<const Effect> effect, const std::string& message) {
    const std::string name = effect ? std::string(effect->name()) : "(null)";
    SCOPED_TRACE(name);
    try {
      registry.add(std::move(effect));
      ADD_FAILURE() << "registered";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
    EXPECT_EQ(registry.names(), before);  // nothing was added
  };
  const auto parameter = [](double lower, double upper, double zero, double typical) {
    return EffectParameter{"p", "", lower, upper, zero, typical, "a parameter"};
  };
  auto good = parameter(0.0, 1.0, 0.0, 0.5);
  good.name = "good";  // the bad tables' parameter is "p": two names, so only the bounds are wrong
  refused(std::make_unique<const Configurable>("shear_softening", std::vector{good}), "registered twice");
  refused(nullptr, "null effect");
  for (const char* name : {"", "two words", "a,b", "a.b", "a=b", "say\"hi\""}) {
    refused(std::make_unique<const Configurable>(name, std::vector{good}),
            "must be non-empty without spaces, commas, dots or '='");
  }
  const auto nan = std::numeric_limits<double>::quiet_NaN();
  const EffectParameter bad_tables[] = {
      parameter(0.1, 1.0, 0.0, 0.5),                                  // the zero value below the lower bound
      parameter(0.0, 1.0, 1.5, 0.5),                                  // ... above the upper bound
      parameter(0.0, 1.0, 0.0, 2.0),                                  // the typical value outside
      parameter(0.0, 1.0, 0.0, -1.0), parameter(1.0, 0.0, 0.5, 0.5),  // bounds the wrong way round
      parameter(nan, 1.0, 0.0, 0.5),                                  // a bound that is not a number
      parameter(0.0, 1.0, nan, 0.5),
  };
  int k = 0;
  for (const auto& table : bad_tables) {
    // A bad parameter after a good one is found too.
    refused(
        std::make_unique<const Configurable>("bad_table_" + std::to_string(k++), std::vector{good, table}),
        "has its zero or typical value outside its bounds");
  }
}

}  // namespace
}  // namespace bondlab::contactlaw
