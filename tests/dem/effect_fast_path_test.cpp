// The statically typed laws of the extended law with strength_scatter, rolling_friction and
// bond_rolling, alone and together (dem/src/effect_laws.hpp), against the general path of the extended law
// (EngineSettings::effect_fast_paths = false): a bonded packing squeezed until bonds break, with
// contact and local damping and gravity, gives the same bits on the fast path's AVX2 walk, on its
// scalar walk and on the general path (positions, velocities, spins, wall forces and every
// contact's state, forces and moment), and on one thread and two.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/engine.hpp"
#include "effect_helpers.hpp"
#include "lattice.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;
using test::closing_walls;
using test::packed_shuffled;

enum class Path { fast_simd, fast_scalar, general };

// A run's results: the discs' kinematics and the walls' forces, then every contact's record, the
// bonds broken and the moments' largest magnitude, and the engine's account of its kernel.
struct Outcome {
  std::vector<double> values;
  std::int64_t broken = 0;
  double largest_moment = 0.0;
  std::string kernel;
};

Outcome run(const Particles& discs, const Walls& walls, const cl::ExtendedLaw& law, Path path, int threads) {
  omp_set_num_threads(threads);
  EngineSettings s;
  s.contact_damping = 0.05;
  s.local_damping = 0.1;
  s.gravity_y = -9.81;
  s.adapt_threads = false;
  s.simd_contacts = path == Path::fast_simd;
  s.simd_max_intact_share = 1.0;  // the AVX2 walk at every step, intact bonds and all
  s.effect_fast_paths = path != Path::general;
  Engine e(discs, walls, law, s);
  e.run(30);
  e.bond_contacts(1e-4);
  e.run(300);
  Outcome out;
  const Particles& p = e.particles();
  for (const auto* field : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.theta})
    out.values.insert(out.values.end(), field->begin(), field->end());
  for (int w = 0; w < 4; ++w) out.values.push_back(e.walls().force[w]);
  for (const auto& c : e.contact_records()) {
    const auto& st = c.state;
    out.values.insert(
        out.values.end(),
        {static_cast<double>(c.i), static_cast<double>(c.j), st.u_n, st.u_s, static_cast<double>(st.status),
         st.slip, st.u_n_at_event, st.peak_at_break, st.u_r, st.history[0], c.gap0, c.f_n, c.f_s, c.moment});
    out.largest_moment = std::max(out.largest_moment, std::abs(c.moment));
  }
  const auto b = e.bond_counts();
  out.broken = b.broken_tension + b.broken_shear + b.crushed;
  out.kernel = e.contact_kernel();
  omp_set_num_threads(1);
  return out;
}

// The same doubles bit for bit (a −0 against a +0 counts as a difference).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  return std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
    return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
  });
}

cl::ExtendedLaw law_with(const std::string& name, const std::vector<std::pair<std::string, double>>& values) {
  return cl::ExtendedLaw(cl::paper_dem(300.0), {test::effect(name, values)});
}

TEST(DemEffectFastPath, EachFastLawGivesTheGeneralPathsBitsOnTheSimdAndTheScalarWalk) {
  const Particles discs = packed_shuffled(14, 13);  // 196 discs
  const Walls walls = closing_walls(14, 0.6);       // fast enough to break bonds
  const std::vector<std::tuple<std::string, cl::ExtendedLaw>> laws{
      {"strength_scatter", law_with("strength_scatter", {{"cv", 0.3}, {"seed", 7.0}})},
      {"rolling_friction", law_with("rolling_friction", {{"k_r", 5.0}, {"mu_r", 0.05}})}};
  for (const auto& [name, law] : laws) {
    const Outcome general = run(discs, walls, law, Path::general, 1);
    EXPECT_GT(general.broken, 10) << name << ": bonds broken";
    if (name == "rolling_friction") {
      EXPECT_GT(general.largest_moment, 0.0) << "contacts carry moments";
    }
    EXPECT_EQ(general.kernel.find("statically typed"), std::string::npos) << general.kernel;
    for (const Path path : {Path::fast_simd, Path::fast_scalar}) {
      const Outcome fast = run(discs, walls, law, path, 1);
      EXPECT_TRUE(same_bits(general.values, fast.values))
          << name << (path == Path::fast_simd ? " SIMD" : " scalar");
      EXPECT_EQ(general.broken, fast.broken) << name;
      EXPECT_NE(fast.kernel.find("statically typed"), std::string::npos) << fast.kernel;
      EXPECT_NE(fast.kernel.find(name), std::string::npos) << fast.kernel;
    }
  }
}

// bond_rolling alone and every list of the three effects together (each fast law's scalar walk:
// the lanes run one of the first two alone): bonds that break on the ellipse, moments on intact
// bonds and on contacts without bond, strengths scattered, in the general path's bits on one
// thread and two.
TEST(DemEffectFastPath, BondRollingAndTheEffectsTogetherGiveTheGeneralPathsBits) {
  const Particles discs = packed_shuffled(34, 11);  // 1,156 discs: two threads' ranges
  const Walls walls = closing_walls(34, 0.6);
  const auto scatter = test::effect("strength_scatter", {{"cv", 0.3}, {"seed", 7.0}});
  const auto friction = test::effect("rolling_friction", {{"k_r", 5.0}, {"mu_r", 0.05}});
  const auto rolling = test::effect("bond_rolling", {{"k_r", 20.0}, {"M_b0", 0.05}});
  const std::vector<std::tuple<std::string, std::vector<cl::ActiveEffect>>> lists{
      {"bond_rolling", {rolling}},
      {"strength_scatter, bond_rolling", {scatter, rolling}},
      {"bond_rolling, rolling_friction", {rolling, friction}},
      {"rolling_friction, strength_scatter", {friction, scatter}},
      {"strength_scatter, bond_rolling, rolling_friction", {scatter, rolling, friction}}};
  for (const auto& [names, effects] : lists) {
    const cl::ExtendedLaw law(cl::paper_dem(300.0), effects);
    const Outcome general = run(discs, walls, law, Path::general, 1);
    EXPECT_GT(general.broken, 10) << names << ": bonds broken";
    if (names != "rolling_friction, strength_scatter") {
      EXPECT_GT(general.largest_moment, 0.0) << names << ": contacts carry moments";
    }
    const Outcome fast = run(discs, walls, law, Path::fast_scalar, 1);
    EXPECT_TRUE(same_bits(general.values, fast.values)) << names;
    EXPECT_EQ(general.broken, fast.broken) << names;
    EXPECT_NE(fast.kernel.find("the base law with " + names + ", statically typed: scalar walk"),
              std::string::npos)
        << fast.kernel;
    EXPECT_TRUE(same_bits(general.values, run(discs, walls, law, Path::fast_simd, 2).values)) << names;
  }
}

// bond_rolling's moment decides bonds' failure: a small peak moment breaks more bonds than one too
// large to matter, on the fast path as on the general one.
TEST(DemEffectFastPath, BondRollingsPeakMomentBreaksBondsOnTheFastPath) {
  const Particles discs = packed_shuffled(14, 13);
  const Walls walls = closing_walls(14, 0.6);
  const auto broken_with = [&](double m_b0, Path path) {
    const cl::ExtendedLaw law(cl::paper_dem(300.0),
                              {test::effect("bond_rolling", {{"k_r", 20.0}, {"M_b0", m_b0}})});
    return run(discs, walls, law, path, 1).broken;
  };
  const auto weak = broken_with(0.01, Path::fast_scalar), strong = broken_with(1e4, Path::fast_scalar);
  EXPECT_GT(weak, strong);
  EXPECT_EQ(weak, broken_with(0.01, Path::general));
}

// Strength scatter without bonds that draw (cv 0: every factor 1) and a rolling spring with no
// cap (μ_r 0: the moment of a contact without bond is always cut back to zero) are edge cases of
// the lanes' arithmetic: still the general path's bits.
TEST(DemEffectFastPath, TheFastLawsAtTheirZeroValuesGiveTheGeneralPathsBits) {
  const Particles discs = packed_shuffled(12, 3);
  const Walls walls = closing_walls(12, 0.6);
  for (const auto& law : {law_with("strength_scatter", {}), law_with("rolling_friction", {{"k_r", 5.0}}),
                          law_with("rolling_friction", {{"mu_r", 0.05}})}) {
    const Outcome general = run(discs, walls, law, Path::general, 1);
    EXPECT_TRUE(same_bits(general.values, run(discs, walls, law, Path::fast_simd, 1).values));
    EXPECT_TRUE(same_bits(general.values, run(discs, walls, law, Path::fast_scalar, 1).values));
  }
}

// Enough pairs (more than 2,048) for the step to split the discs between two threads, whose
// cross contacts the fast laws compute in the heads: the bits of one thread and of the general path.
TEST(DemEffectFastPath, TheFastLawsGiveTheSameBitsOnOneAndTwoThreads) {
  const Particles discs = packed_shuffled(34, 5);  // 1,156 discs, about 2,200 pairs
  const Walls walls = closing_walls(34, 0.6);
  for (const auto& law : {law_with("strength_scatter", {{"cv", 0.3}}),
                          law_with("rolling_friction", {{"k_r", 5.0}, {"mu_r", 0.05}})}) {
    const Outcome general = run(discs, walls, law, Path::general, 1);
    for (const Path path : {Path::fast_simd, Path::fast_scalar}) {
      EXPECT_TRUE(same_bits(general.values, run(discs, walls, law, path, 1).values));
      EXPECT_TRUE(same_bits(general.values, run(discs, walls, law, path, 2).values));
    }
  }
}

}  // namespace
}  // namespace bondlab::dem
