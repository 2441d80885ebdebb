// The base law and the extended law are one state machine: on long random loading paths that
// visit every branch (tension break, crushing, shear break under tension and under compression,
// reversal while sliding, opening and closing), BondLaw and ExtendedLaw without effects (and with
// every effect at its zero value) return the same bits at every update.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"

namespace bondlab::contactlaw {
namespace {

struct BranchVisits {
  int tension_breaks = 0, crushings = 0, shear_breaks_in_tension = 0, shear_breaks_in_compression = 0;
  int reversals_while_sliding = 0, openings = 0, closings = 0;
};

// Drives both laws along `paths` random paths and compares every update bit for bit.
void compare_on_random_paths(const BondLaw& base, const ExtendedLaw& extended, int paths, std::uint64_t seed,
                             BranchVisits& visits) {
  const auto& p = base.parameters();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double crush = std::isfinite(p.R_cb) ? p.R_cb : 10.0 * std::max(p.R_tb, 1000.0);
  const double tension = std::max(p.R_tb, 100.0);
  for (int path = 0; path < paths; ++path) {
    auto sb = base.initial_state();
    auto se = extended.initial_state();
    double f_s_previous = 0.0;
    for (int segment = 0; segment < 8; ++segment) {
      // Each segment drifts towards a normal force between 1.3 R_tb of tension and 1.2 R_cb of
      // compression and shears back and forth with an amplitude up to twice the strength there.
      const double f_target = -1.3 * tension + unit(rng) * (1.3 * tension + 1.2 * crush);
      const double u_target = f_target >= 0.0 ? f_target / p.k_c : f_target / p.k_t;
      const double amplitude = 2.0 * unit(rng) * std::max(peak_shear_strength(p, f_target), 500.0) / p.k_s;
      const int steps = 20 + static_cast<int>(unit(rng) * 60.0);
      for (int k = 0; k < steps; ++k) {
        const double du_n = 0.25 * (u_target - sb.u_n) + 0.02 * std::fabs(u_target) * noise(rng);
        const double du_s =
            amplitude * (std::sin(0.3 * (k + 1)) - std::sin(0.3 * k)) + 0.05 * amplitude * noise(rng);
        const auto before = sb;
        const auto fb = base.update(sb, du_n, du_s);
        const auto fe = extended.update(se, du_n, du_s);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(fb.f_n), std::bit_cast<std::uint64_t>(fe.f_n))
            << path << " " << k;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(fb.f_s), std::bit_cast<std::uint64_t>(fe.f_s))
            << path << " " << k;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(sb.u_n), std::bit_cast<std::uint64_t>(se.u_n))
            << path << " " << k;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(sb.u_s), std::bit_cast<std::uint64_t>(se.u_s))
            << path << " " << k;
        ASSERT_EQ(sb.status, se.status) << path << " " << k;
        if (before.status == BondStatus::intact && sb.status != BondStatus::intact) {
          visits.tension_breaks += sb.status == BondStatus::broken_tension;
          visits.crushings += sb.status == BondStatus::crushed;
          if (sb.status == BondStatus::broken_shear) {
            (before.u_n < 0.0 ? visits.shear_breaks_in_tension : visits.shear_breaks_in_compression)++;
          }
        }
        if (sb.status != BondStatus::intact && before.status != BondStatus::intact) {
          const bool sliding = fb.f_n > 0.0 && std::fabs(fb.f_s) == base.residual_strength(fb.f_n);
          visits.reversals_while_sliding += sliding && fb.f_s * f_s_previous < 0.0;
          visits.openings += before.u_n > 0.0 && sb.u_n <= 0.0;
          visits.closings += before.u_n <= 0.0 && sb.u_n > 0.0;
        }
        f_s_previous = fb.f_s;
      }
    }
  }
}

void expect_every_branch(const BranchVisits& v, bool crushes) {
  EXPECT_GT(v.tension_breaks, 0);
  if (crushes) {
    EXPECT_GT(v.crushings, 0);
  }
  EXPECT_GT(v.shear_breaks_in_tension, 0);
  EXPECT_GT(v.shear_breaks_in_compression, 0);
  EXPECT_GT(v.reversals_while_sliding, 0);
  EXPECT_GT(v.openings, 0);
  EXPECT_GT(v.closings, 0);
}

TEST(OneLaw, ExtendedLawWithoutEffectsIsTheBaseLawBitForBit) {
  for (const auto& p : {paper_rod(), paper_dem(1000.0), paper_dem(2000.0)}) {
    const BondLaw base(p);
    const ExtendedLaw extended(p, {});
    BranchVisits visits;
    compare_on_random_paths(base, extended, 400, 11, visits);
    expect_every_branch(visits, std::isfinite(p.R_cb));
  }
}

TEST(OneLaw, EveryEffectAtItsZeroValueIsTheBaseLawBitForBit) {
  const BondLaw base(paper_rod());
  for (const auto* effect : EffectRegistry::instance().all()) {
    ActiveEffect zero{effect, {}};
    for (const auto& parameter : effect->parameters()) zero.values.push_back(parameter.zero);
    const ExtendedLaw extended(paper_rod(), {zero});
    SCOPED_TRACE(std::string(effect->name()));
    BranchVisits visits;
    compare_on_random_paths(base, extended, 60, 5, visits);
  }
}

TEST(OneLaw, AFrictionalLawWithoutBondIsTheSameToo) {
  const BondLaw base(paper_dem(0.0));
  const ExtendedLaw extended(paper_dem(0.0), {});
  BranchVisits visits;
  compare_on_random_paths(base, extended, 200, 17, visits);
  EXPECT_GT(visits.reversals_while_sliding, 0);
  EXPECT_GT(visits.openings, 0);
}

TEST(OneLaw, AnOpenContactRestsLikeTheUpdateLeavesIt) {
  const BondLaw law(paper_rod());
  auto s = law.initial_state();
  (void)law.update(s, -1.0, 0.0);  // far beyond the tensile strength
  ASSERT_EQ(s.status, BondStatus::broken_tension);
  auto rested = s;
  EXPECT_TRUE(law.rests_open(rested, s.u_n));
  EXPECT_EQ(rested.u_n, 0.0);
  EXPECT_EQ(rested.status, BondStatus::broken_tension);
  auto intact = law.initial_state();
  EXPECT_FALSE(law.rests_open(intact, -1e-9));  // a bond acts across the gap
  // A cohesive zone after the tensile break (tension_softening) also acts across the gap.
  const Effect* softening = EffectRegistry::instance().find("tension_softening");
  ASSERT_NE(softening, nullptr);
  const ExtendedLaw cohesive(paper_rod(), {{softening, {1e-4}}});
  auto c = cohesive.initial_state();
  const double u_break = -1.0001 * paper_rod().R_tb / paper_rod().k_t;
  (void)cohesive.update(c, u_break, 0.0);
  ASSERT_EQ(c.status, BondStatus::broken_tension);
  EXPECT_FALSE(cohesive.rests_open(c, u_break - 1e-5));
  EXPECT_TRUE(cohesive.rests_open(c, u_break - 2e-4));  // beyond delta_t: nothing left
}

// The base law's branch-free update of a contact without bond (what the DEM's SIMD kernel
// repeats): on a touching contact the state and forces of the extended law's general update (no
// effects), on an open one what rests_open leaves and no force.
TEST(OneLaw, TheBranchFreeUpdateWithoutBondIsTheGeneralOne) {
  const BondLaw base(paper_dem(1000.0));
  const ExtendedLaw general(paper_dem(1000.0), {});
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int slid = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const BondStatus status = std::array{BondStatus::unbonded, BondStatus::broken_tension,
                                         BondStatus::broken_shear, BondStatus::crushed}[trial % 4];
    BondState s;
    s.status = status;
    s.u_n = 2e-5 * u(rng);
    s.u_s = 2e-5 * u(rng);
    ExtendedState e;
    static_cast<BondState&>(e) = s;
    const double du_n = 1e-5 * u(rng), du_s = 2e-5 * u(rng);
    BondState touching = s;
    const ContactForces f = base.update_without_bond(touching, du_n, du_s, false);
    const ContactForces g = general.update(e, du_n, du_s);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(f.f_n), std::bit_cast<std::uint64_t>(g.f_n));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(f.f_s), std::bit_cast<std::uint64_t>(g.f_s));
    EXPECT_EQ(touching.u_n, e.u_n);
    EXPECT_EQ(touching.u_s, e.u_s);
    EXPECT_EQ(touching.status, status);
    slid += std::fabs(f.f_s) < std::fabs(base.parameters().k_s * (s.u_s + du_s));
    BondState open = s, rested = s;
    const ContactForces z = base.update_without_bond(open, du_n, du_s, true);
    EXPECT_TRUE(base.rests_open(rested, s.u_n + du_n));
    EXPECT_EQ(z.f_n, 0.0);
    EXPECT_EQ(z.f_s, 0.0);
    EXPECT_EQ(open, rested);
  }
  EXPECT_GT(slid, 100);  // the Coulomb cap was exercised
}

}  // namespace
}  // namespace bondlab::contactlaw
