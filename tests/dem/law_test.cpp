// The engine runs any law: the extended law without effects is the base law's engine bit for bit,
// the extended state survives capture and restore, and the rod tests run through the engine's own
// contact code agree with the single-contact driver for the base law and every built-in effect.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <vector>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/dem/engine.hpp"
#include "bondlab/dem/rod_engine.hpp"
#include "bondlab/dem/state.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;

// A square lattice of nearly touching discs with random velocities and spins, between walls that
// close on it: bonds form at every neighbour, then break in tension, shear and slide.
Particles lattice(int n_side, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  for (int a = 0; a < n_side; ++a) {
    for (int b = 0; b < n_side; ++b) {
      p.add(a * 8.0e-3, b * 8.0e-3, 4.0e-3 - 0.02e-3 * (1.0 + u(rng)), 2650.0, 1.0);
      p.vx.back() = 0.3 * u(rng);
      p.vy.back() = 0.3 * u(rng);
      p.omega.back() = 40.0 * u(rng);
    }
  }
  return p;
}

Walls closing_walls(int n_side) {
  Walls w;
  const double edge = (n_side - 1) * 8.0e-3;
  w.pos = {-4.0e-3, edge + 4.0e-3, -4.0e-3, edge + 4.0e-3};
  w.vel = {0.5, -0.5, 0.5, -0.5};
  return w;
}

Engine bonded(const cl::AnyLaw& law, int n_side) {
  omp_set_num_threads(1);
  EngineSettings s;
  s.local_damping = 0.1;
  Engine e(lattice(n_side, 9), closing_walls(n_side), law, s);
  (void)e.bond_contacts(1e-4);
  return e;
}

cl::ActiveEffect typical(const cl::Effect* effect) {
  cl::ActiveEffect a{effect, {}};
  for (const auto& parameter : effect->parameters()) a.values.push_back(parameter.typical);
  return a;
}

TEST(DemLaw, ExtendedLawWithoutEffectsRunsTheBaseLawBitForBit) {
  const auto p = cl::paper_dem(1000.0);
  Engine base = bonded(cl::BondLaw(p), 24);
  Engine extended = bonded(cl::ExtendedLaw(p, {}), 24);
  base.run(1500);
  extended.run(1500);
  const auto counts = base.bond_counts();
  ASSERT_GT(counts.broken_tension + counts.broken_shear, 0) << "the test must break bonds";
  EXPECT_EQ(base.particles().x, extended.particles().x);
  EXPECT_EQ(base.particles().y, extended.particles().y);
  EXPECT_EQ(base.particles().omega, extended.particles().omega);
  EXPECT_EQ(counts.broken_shear, extended.bond_counts().broken_shear);
  EXPECT_EQ(base.elastic_energy(), extended.elastic_energy());
}

TEST(DemLaw, EffectsChangeTheSampleAndTheirStateSurvivesARestore) {
  std::vector<cl::ActiveEffect> all;
  for (const auto* effect : cl::EffectRegistry::instance().all()) all.push_back(typical(effect));
  const auto p = cl::paper_dem(1000.0);
  const cl::ExtendedLaw law(p, all);
  Engine whole = bonded(law, 20);
  Engine first = bonded(law, 20);
  whole.run(1200);
  first.run(600);
  const auto saved = capture(first);
  Engine resumed = restore_engine(saved, law, first.settings());
  resumed.run(600);
  EXPECT_EQ(whole.particles().x, resumed.particles().x);
  EXPECT_EQ(whole.particles().y, resumed.particles().y);
  // The extended history is in the records (slip after shear breaks, the normal displacement at a
  // tensile break), and the effects make a different sample from the base law's.
  bool slip = false, event = false;
  for (const auto& c : capture(whole).contacts) {
    slip = slip || c.state.slip > 0.0;
    event = event || c.state.u_n_at_event != 0.0;
  }
  EXPECT_TRUE(slip);
  EXPECT_TRUE(event);
  Engine base = bonded(cl::BondLaw(p), 20);
  base.run(1200);
  EXPECT_NE(base.particles().x, whole.particles().x);
}

std::vector<cl::RodTestSpec> suite(const cl::BondParameters& p) {
  auto specs = cl::paper_suite(p, 120);
  // Shear under half the tensile strength (not at it: a held force equal to R_tb breaks or not by
  // the last bit of the Newton iteration that holds it).
  const double tension = -0.5 * std::max(p.R_tb, 1000.0);
  specs.push_back(
      {"S-t", cl::TestType::shear, tension, specs.back().max_displacement, specs.back().increment});
  return specs;
}

void expect_drivers_agree(const cl::AnyLaw& law, const std::string& what) {
  const auto specs = suite(cl::parameters_of(law));
  std::vector<cl::RodTestRun> rod;
  std::visit(
      [&](const auto& l) {
        for (const auto& s : specs) rod.push_back(cl::run_rod_test(l, s));
      },
      law);
  const auto dem = run_rod_tests_in_dem(law, specs);
  const auto agreement = compare_drivers(dem, rod);
  EXPECT_TRUE(agreement.consistent) << what << ": " << agreement.inconsistency;
  EXPECT_LE(agreement.at_failure, 4 * specs.size()) << what;  // only the samples next to a jump
  EXPECT_LE(agreement.worst_relative, 1e-9)
      << what << ": " << agreement.test_id << " sample " << agreement.sample;
  EXPECT_GT(agreement.samples, 800u);
}

TEST(DemLaw, RodTestsInTheEngineAgreeWithTheRodDriverForTheBaseLaw) {
  expect_drivers_agree(cl::BondLaw(cl::paper_rod()), "paper-rod");
  expect_drivers_agree(cl::BondLaw(cl::paper_dem(1000.0)), "paper-dem 1 kN");
  expect_drivers_agree(cl::BondLaw(cl::paper_dem(0.0)), "paper-dem unbonded");
}

TEST(DemLaw, RodTestsInTheEngineAgreeWithTheRodDriverForEveryEffect) {
  for (const auto* effect : cl::EffectRegistry::instance().all()) {
    expect_drivers_agree(cl::ExtendedLaw(cl::paper_rod(), {typical(effect)}), std::string(effect->name()));
  }
}

}  // namespace
}  // namespace bondlab::dem
