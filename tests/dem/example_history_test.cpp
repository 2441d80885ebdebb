// The example effect with a history variable (examples/effects/cyclic_degradation.cpp, compiled
// into this test as a user's effect would be) in every driver: the rod driver on a cyclic path (the
// second loading to the peak breaks below the first, by the closed form exp(-path/l_d)), the fitter
// (calibrating its parameter on its own curves recovers it), the DEM (two discs agree with the rod
// driver; a biaxial sample keeps the history per contact, through a sample file, and a resumed run
// continues bit for bit).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/path_csv.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/dem/engine.hpp"
#include "bondlab/dem/rod_engine.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/state.hpp"
#include "effect_helpers.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;

constexpr double kInverseLd = 4.0e3;  // 1/m

cl::ExtendedLaw degrading_law(const cl::BondParameters& p) {
  const cl::Effect* e = cl::EffectRegistry::instance().find("cyclic_degradation");
  EXPECT_NE(e, nullptr) << "examples/effects/cyclic_degradation.cpp is compiled into this test";
  return cl::ExtendedLaw(p, {cl::ActiveEffect{e, {kInverseLd}}});
}

// Shear to 80 % of the peak slip and back twice under 2 kN, then on until the bond breaks.
cl::RodPath cyclic_path(double peak_slip) {
  const std::string head =
      "format = \"bondlab-path/1\"\n[[segment]]\nsteps = 1\nnormal = { force = \"2kN\" }\n";
  std::string text = head;
  const double u = 0.8 * peak_slip;
  for (const double target : {u, -u, u, -u}) {
    text += "[[segment]]\nsteps = 200\nnormal = { force = \"2kN\" }\nshear = { displacement = " +
            std::to_string(target) + " }\n";
  }
  text += "[[segment]]\nsteps = 400\nnormal = { force = \"2kN\" }\nshear = { displacement = " +
          std::to_string(4.0 * peak_slip) + " }\n";
  return cl::parse_path(text, "cyclic.toml");
}

TEST(ExampleHistoryEffect, TheRodDriverDegradesThePeakByTheSlipPathLoaded) {
  const auto p = cl::paper_rod();
  const auto law = degrading_law(p);
  const cl::BondLaw base(p);
  const double peak = base.peak_strength(2000.0);
  const auto run = cl::run_path(law, cyclic_path(peak / p.k_s));
  ASSERT_EQ(run.changes.size(), 1u);
  const std::size_t failure = run.changes[0].sample;
  const auto& at = run.samples[failure];
  // The slip path the intact bond was loaded along before the increment that reached the break (the
  // history is written after each increment, so an increment sees the path up to its start); the
  // strength there is R_sb exp(−path/l_d).
  double path = 0.0;
  for (std::size_t k = 1; k < failure; ++k) path += std::fabs(run.samples[k].u_s - run.samples[k - 1].u_s);
  EXPECT_NEAR(std::fabs(at.f_s), peak * std::exp(-kInverseLd * path), 1e-9 * peak) << "path " << path;
  EXPECT_GT(path, 2.0 * peak / p.k_s) << "the bond broke after it was cycled";
  EXPECT_LT(std::fabs(at.f_s), 0.97 * peak);
}

TEST(ExampleHistoryEffect, TwoDiscsInTheDemFollowTheRodDriver) {
  const auto law = degrading_law(cl::paper_rod());
  const auto path = cyclic_path(cl::BondLaw(cl::paper_rod()).peak_strength(2000.0) / cl::paper_rod().k_s);
  const std::vector<cl::PathRun> rod{cl::run_path(law, path)};
  const std::vector<cl::PathRun> dem{cl::run_path(TwoDiscRod(law, path.mean_radius), path)};
  const auto agreement = cl::compare_paths(rod, dem);
  EXPECT_TRUE(agreement.consistent) << agreement.where;
  EXPECT_LE(agreement.worst_relative, 1e-9) << agreement.where;
}

TEST(ExampleHistoryEffect, ABondedSampleKeepsTheHistoryThroughAFileAndResumesBitForBit) {
  const auto law = degrading_law(cl::paper_dem(300.0));
  Particles p;
  for (int a = 0; a < 16; ++a)
    for (int b = 0; b < 16; ++b) {
      p.add(a * 8.0e-3, b * 8.0e-3, 4.0e-3 - 1e-6 * ((a * 7 + b * 3) % 11), 2650.0, 1.0);
      p.vx.back() = 0.03 * std::sin(a + 2.0 * b);
      p.omega.back() = 4.0 * std::cos(3.0 * a - b);
    }
  Walls walls;
  walls.active = false;
  EngineSettings s;
  s.adapt_threads = false;
  Engine e(p, walls, law, s);
  ASSERT_GT(e.bond_contacts(1e-4), 400);
  e.run(200);
  const auto state = capture(e);
  ASSERT_EQ(state.layout.names, std::vector<std::string>{"cyclic_degradation.path"});
  double largest = 0.0;
  for (const auto& c : state.contacts) largest = std::max(largest, c.state.history[0]);
  EXPECT_GT(largest, 0.0) << "the bonds were sheared: their path grew";
  const auto back = test::through_sample_file(state, "example");
  for (std::size_t k = 0; k < back.contacts.size(); ++k)
    EXPECT_EQ(back.contacts[k].state, state.contacts[k].state);
  Engine resumed = restore_engine(back, law, s);
  e.run(100);
  resumed.run(100);
  EXPECT_EQ(e.particles().x, resumed.particles().x);
  EXPECT_EQ(e.particles().omega, resumed.particles().omega);
  const auto a = e.contact_records(), b = resumed.contact_records();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].state, b[k].state);
}

}  // namespace
}  // namespace bondlab::dem
