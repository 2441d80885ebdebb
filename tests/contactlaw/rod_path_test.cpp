// Rod loading paths: the paper's tests as paths, torsion and shear-torsion against the complete
// model's closed forms (rolling stiffness, peak moment, the elliptical envelope), cyclic shear, a
// force the contact cannot carry, and the path file's bad input named at its line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::contactlaw {
namespace {

RodPath path_of(const std::string& text) { return parse_path(text, "path.toml"); }

const std::string kHead = "format = \"bondlab-path/1\"\n";

std::string held_normal(const std::string& force, const std::string& controls, int steps) {
  return kHead + "[[segment]]\nsteps = 1\nnormal = { force = \"" + force +
         "\" }\n[[segment]]\nsteps = " + std::to_string(steps) + "\nnormal = { force = \"" + force +
         "\" }\n" + controls;
}

ActiveEffect effect(std::string_view name, std::vector<std::pair<std::string, double>> values) {
  const Effect* e = EffectRegistry::instance().find(name);
  EXPECT_NE(e, nullptr) << name;
  ActiveEffect a{e, {}};
  for (const auto& p : e->parameters()) a.values.push_back(p.zero);
  for (const auto& [key, v] : values) {
    for (std::size_t k = 0; k < e->parameters().size(); ++k)
      if (e->parameters()[k].name == key) a.values[k] = v;
  }
  return a;
}

constexpr double kKr = 2.0e3, kMb0 = 5.0, kMr = 1.0, kNr = 0.3;

ExtendedLaw rolling_law(double mu_r = 0.0) {
  return ExtendedLaw(paper_rod(),
                     {effect("bond_rolling", {{"k_r", kKr}, {"M_b0", kMb0}, {"m_r", kMr}, {"n_r", kNr}}),
                      effect("rolling_friction", {{"k_r", 500.0}, {"mu_r", mu_r}})});
}

double peak_moment(double f_n) { return kMb0 * std::pow(1.0 + kMr * f_n / paper::eq1_R_tb, kNr); }

TEST(RodPaths, ThePaperShearTestAsAPathGivesTheClassicCurve) {
  const BondLaw law(paper_rod());
  const auto run = run_path(law, path_of(held_normal("4kN", "shear = { displacement = \"0.3mm\" }\n", 500)));
  const auto classic = run_rod_test(law, RodTestSpec{"S3", TestType::shear, 4000.0, 0.3e-3, 0.3e-3 / 500});
  ASSERT_FALSE(run.stopped) << *run.stopped;
  ASSERT_EQ(run.changes.size(), 1u);
  EXPECT_EQ(run.changes[0].to, BondStatus::broken_shear);
  // Every classic sample has a path sample at the same slip with the same force (1e-9 of the peak).
  const double peak = law.peak_strength(4000.0);
  std::size_t matched = 0;
  for (std::size_t k = 0; k < classic.curve.displacement.size(); ++k) {
    for (const auto& s : run.samples) {
      if (s.segment != 1 || std::fabs(s.u_s - classic.curve.displacement[k]) > 1e-15) continue;
      EXPECT_NEAR(s.f_s, classic.curve.force[k], 1e-9 * peak) << "slip " << s.u_s;
      ++matched;
      break;
    }
  }
  EXPECT_GE(matched, 500u);
  // The failure sample is the law's strength.
  EXPECT_NEAR(run.samples[run.changes[0].sample].f_s, peak, 1e-9 * peak);
  for (const auto& s : run.samples) {
    if (s.segment == 1) {
      EXPECT_NEAR(s.f_n, 4000.0, 1e-6);
    }
  }
}

TEST(RodPaths, TorsionFollowsTheRollingSpringAndFailsAtThePeakMoment) {
  const auto law = rolling_law(0.1);
  const auto run =
      run_path(law, path_of(held_normal("4kN", "rotation = { displacement = \"0.02rad\" }\n", 400)));
  ASSERT_EQ(run.changes.size(), 1u);
  const auto& at = run.samples[run.changes[0].sample];
  EXPECT_NEAR(at.moment, peak_moment(4000.0), 1e-9 * peak_moment(4000.0));
  EXPECT_NEAR(at.moment / at.theta, kKr, 1e-9 * kKr);
  // After the break the moment is the rolling friction mu_r F_n r̄.
  const double residual = 0.1 * 4000.0 * paper::rod_radius;
  EXPECT_NEAR(run.samples.back().moment, residual, 1e-9 * residual);
  EXPECT_NEAR(run.samples.back().f_s, 0.0, 1e-9);  // no shear was applied
}

TEST(RodPaths, ShearTorsionFailsOnTheEllipticalEnvelope) {
  const auto law = rolling_law();
  for (const char* rotation : {"0.002rad", "0.005rad", "0.02rad"}) {
    const auto run = run_path(
        law, path_of(held_normal("4kN",
                                 "shear = { displacement = \"0.2mm\" }\nrotation = { displacement = \"" +
                                     std::string(rotation) + "\" }\n",
                                 400)));
    ASSERT_EQ(run.changes.size(), 1u) << rotation;
    const auto& at = run.samples[run.changes[0].sample];
    const double r_sb = law.peak_strength(at.f_n);
    const double share = std::pow(at.f_s / r_sb, 2) + std::pow(at.moment / peak_moment(at.f_n), 2);
    EXPECT_NEAR(share, 1.0, 1e-9) << rotation << ": F_s " << at.f_s << ", M " << at.moment;
    EXPECT_LT(at.f_s, r_sb) << "the moment lowers the shear force at failure";
  }
}

TEST(RodPaths, CyclicShearBelowThePeakIsElasticAndThenBreaks) {
  const BondLaw law(paper_rod());
  const auto run =
      run_path(law, path_of(held_normal("2kN",
                                        "shear = { displacement = \"0.05mm\" }\n[[segment]]\nsteps = "
                                        "200\nshear = { displacement = \"-0.05mm\" }\n[[segment]]\nsteps "
                                        "= 300\nshear = { displacement = \"0.3mm\" }\n",
                                        100)));
  ASSERT_EQ(run.changes.size(), 1u);
  for (const auto& s : run.samples) {
    if (s.segment == 1 || s.segment == 2) {
      EXPECT_NEAR(s.f_s, paper::rod_k_s * s.u_s, 1e-6) << s.u_s;
    }
  }
  EXPECT_EQ(run.samples[run.changes[0].sample].segment, 3u);
}

TEST(RodPaths, AForceTheContactCannotCarryStopsTheTestWhereItFailed) {
  const BondLaw law(paper_rod());
  const auto run = run_path(law, path_of(held_normal("2kN", "shear = { force = \"10kN\" }\n", 100)));
  ASSERT_TRUE(run.stopped.has_value());
  EXPECT_NE(run.stopped->find("cannot carry"), std::string::npos) << *run.stopped;
  EXPECT_NE(run.stopped->find("shear force target 10000"), std::string::npos) << *run.stopped;
  ASSERT_EQ(run.changes.size(), 1u);
  EXPECT_NEAR(run.samples[run.changes[0].sample].f_s, law.peak_strength(2000.0),
              1e-6 * law.peak_strength(2000.0));
}

void expect_bad(const std::string& text, std::size_t line, const std::string& fragment) {
  try {
    (void)path_of(text);
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(RodPaths, BadPathFilesAreNamedAtTheirLine) {
  expect_bad(kHead + "[[segment]]\nsteps = 2\nnormal = { force = \"1kN\" }\nnormal = { force = \"2kN\" }\n",
             5, "");
  expect_bad(kHead + "[[segment]]\nsteps = 2\ntwist = { displacement = \"1rad\" }\n", 4,
             "unknown degree of freedom");
  expect_bad(kHead + "[[segment]]\nsteps = 2\nshear = { displacement = \"1mm\", force = \"1kN\" }\n", 4,
             "control one quantity");
  expect_bad(kHead + "[[segment]]\nshear = { displacement = \"1mm\" }\n", 2, "missing steps");
  expect_bad(kHead + "[[segment]]\nsteps = 2\nrotation = { displacement = \"1mm\" }\n", 4,
             "rotation.displacement");
  expect_bad(kHead + "[[segment]]\nsteps = 0\n", 3, "steps");
  expect_bad("format = \"other/1\"\n", 1, "bondlab-path/1");
}

}  // namespace
}  // namespace bondlab::contactlaw
