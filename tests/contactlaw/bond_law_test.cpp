#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bondlab/contactlaw/bond_law.hpp"

namespace bondlab::contactlaw {
namespace {

// Loads a fresh bonded contact to normal force f_n (compression positive).
BondState at_normal_force(const BondLaw& law, double f_n) {
  const auto& p = law.parameters();
  auto state = law.initial_state();
  (void)law.update(state, f_n >= 0.0 ? f_n / p.k_c : f_n / p.k_t, 0.0);
  return state;
}

TEST(BondLaw, SlopesEqualTheStiffnesses) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = law.initial_state();
  EXPECT_DOUBLE_EQ(law.update(s, -1e-6, 0.0).f_n, -p.k_t * 1e-6);  // tension
  s = law.initial_state();
  EXPECT_DOUBLE_EQ(law.update(s, 1e-6, 0.0).f_n, p.k_c * 1e-6);  // compression
  s = law.initial_state();
  EXPECT_DOUBLE_EQ(law.update(s, 0.0, 1e-6).f_s, p.k_s * 1e-6);  // shear
  EXPECT_DOUBLE_EQ(law.update(s, 0.0, -2e-6).f_s, -p.k_s * 1e-6);
}

TEST(BondLaw, TensionBreaksAtRtbAndStaysBroken) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = law.initial_state();
  const double at_strength = -p.R_tb / p.k_t;
  EXPECT_DOUBLE_EQ(law.update(s, at_strength, 0.0).f_n, -p.R_tb);  // exactly R_tb: still holds
  EXPECT_EQ(s.status, BondStatus::intact);
  EXPECT_EQ(law.update(s, -1e-12, 0.0).f_n, 0.0);  // beyond: breaks, force drops to zero
  EXPECT_EQ(s.status, BondStatus::broken_tension);
  // Back to the original position and into tension again: no tension is ever carried again.
  (void)law.update(s, -at_strength, 0.0);
  EXPECT_EQ(law.update(s, -1e-6, 0.0).f_n, 0.0);
  // Compression still works, with k_c.
  s.u_n = 0.0;
  EXPECT_DOUBLE_EQ(law.update(s, 1e-6, 0.0).f_n, p.k_c * 1e-6);
  EXPECT_EQ(s.status, BondStatus::broken_tension);
}

TEST(BondLaw, ShearAfterATensionBreakIsFrictionalOnly) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = law.initial_state();
  (void)law.update(s, -2.0 * p.R_tb / p.k_t, 0.0);  // break in tension
  ASSERT_EQ(s.status, BondStatus::broken_tension);
  EXPECT_EQ(law.update(s, 0.0, 1e-4).f_s, 0.0);  // open contact: no shear at all
  // Close it under 4 kN and shear far: the force is bounded by μF_n.
  s.u_n = 0.0;
  const auto loaded = law.update(s, 4000.0 / p.k_c, 0.0);
  EXPECT_NEAR(loaded.f_n, 4000.0, 1e-9);
  const auto sheared = law.update(s, 0.0, 1e-3);
  EXPECT_NEAR(sheared.f_s, p.mu * 4000.0, 1e-9);
  EXPECT_LT(sheared.f_s, p.R_s0);
}

TEST(BondLaw, ShearBreaksAtThePeakAndDropsToTheResidual) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  for (const double f_n : {0.0, 2000.0, 8000.0, 20000.0}) {
    auto s = at_normal_force(law, f_n);
    const double peak = peak_shear_strength(p, f_n);
    auto elastic = law.update(s, 0.0, peak / p.k_s);
    EXPECT_NEAR(elastic.f_s, peak, 1e-9 * peak);
    EXPECT_EQ(s.status, BondStatus::intact) << f_n;
    const auto broken = law.update(s, 0.0, 1e-9);
    EXPECT_EQ(s.status, BondStatus::broken_shear) << f_n;
    EXPECT_NEAR(broken.f_s, p.mu * f_n, 1e-9);
    EXPECT_NEAR(law.update(s, 0.0, 1e-3).f_s, p.mu * f_n, 1e-9);  // slides at the residual
  }
}

TEST(BondLaw, ElasticUnloadReloadBelowThePeakDissipatesNothing) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = at_normal_force(law, 4000.0);
  const auto start = s;
  const double u_peak = peak_shear_strength(p, 4000.0) / p.k_s;
  // A closed loop: out to 90 % of the peak, back to zero, in steps; work = ∮ F du.
  double work = 0.0;
  double f_previous = 0.0;
  const int steps = 1000;
  const double du = 0.9 * u_peak / steps;
  for (int i = 0; i < 2 * steps; ++i) {
    const double step = i < steps ? du : -du;
    const double f = law.update(s, 0.0, step).f_s;
    work += 0.5 * (f + f_previous) * step;
    f_previous = f;
  }
  EXPECT_NEAR(p.k_s * s.u_s, 0.0, 1e-6);
  EXPECT_EQ(s.status, BondStatus::intact);
  EXPECT_NEAR(work, 0.0, 1e-9);
  EXPECT_NEAR(s.u_n, start.u_n, 1e-18);
  // Same for the normal direction, through tension and compression.
  auto n = law.initial_state();
  for (const double u : {1e-5, -2e-5, 0.5e-5, 0.5e-5}) (void)law.update(n, u, 0.0);
  EXPECT_NEAR(law.update(n, 0.0, 0.0).f_n, 0.0, 1e-9);
}

// The energy a state stores is the work done on its springs to bring it there: integrated along a
// path that compresses, shears, pulls into tension and shears back (the trapezoid rule is exact on
// each linear piece; the path has a step boundary where the normal stiffness changes, at u_n = 0),
// and after a bond is gone, an open contact stores nothing.
TEST(BondLaw, ElasticEnergyIsTheWorkDoneOnTheSprings) {
  const BondLaw law(paper_rod());
  auto s = law.initial_state();
  double work = 0.0;
  ContactForces f{};
  const auto move = [&](double du_n, double du_s, int steps) {
    for (int k = 0; k < steps; ++k) {
      const ContactForces before = f;
      f = law.update(s, du_n / steps, du_s / steps);
      work += 0.5 * (before.f_n + f.f_n) * du_n / steps + 0.5 * (before.f_s + f.f_s) * du_s / steps;
      ASSERT_EQ(s.status, BondStatus::intact);
      EXPECT_NEAR(law.elastic_energy(s), work, 1e-9 * work + 1e-15);
    }
  };
  move(1.0e-5, 0.0, 10);   // compression to 2.1 kN (k_c)
  move(0.0, 3.0e-5, 10);   // shear to 1.8 kN, below R_sb
  move(-1.0e-5, 0.0, 10);  // back to u_n = 0 ...
  move(-1.0e-5, 0.0, 10);  // ... and into tension to -0.8 kN (k_t)
  move(0.0, -2.0e-5, 10);  // shear back to 0.6 kN
  EXPECT_NEAR(law.elastic_energy(s), 0.5 * law.parameters().k_t * 1e-10 + 0.5 * law.parameters().k_s * 1e-10,
              1e-9 * work);
  // Break the bond in tension and open the contact: no spring is loaded.
  (void)law.update(s, -1.0e-4, 0.0);
  ASSERT_EQ(s.status, BondStatus::broken_tension);
  EXPECT_EQ(law.elastic_energy(s), 0.5 * law.parameters().k_s * s.u_s * s.u_s);
  EXPECT_EQ(s.u_s, 0.0);
}

TEST(BondLaw, ShearReversalAfterABreak) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  const double f_n = 4000.0;
  auto s = at_normal_force(law, f_n);
  (void)law.update(s, 0.0, 1e-3);  // past the peak: residual μF_n
  ASSERT_EQ(s.status, BondStatus::broken_shear);
  const double residual = p.mu * f_n;
  // Reversal unloads elastically from the residual ...
  EXPECT_NEAR(law.update(s, 0.0, -residual / p.k_s).f_s, 0.0, 1e-9);
  // ... and slides the other way at -μF_n after a further residual/k_s.
  EXPECT_NEAR(law.update(s, 0.0, -2.0 * residual / p.k_s).f_s, -residual, 1e-9);
  EXPECT_NEAR(law.update(s, 0.0, -1e-3).f_s, -residual, 1e-9);
}

TEST(BondLaw, ShearReversalOfAnIntactBondIsElastic) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = at_normal_force(law, 2000.0);
  const double u = 0.8 * p.R_s0 / p.k_s;
  (void)law.update(s, 0.0, u);
  EXPECT_NEAR(law.update(s, 0.0, -2.0 * u).f_s, -p.k_s * u, 1e-6);
  EXPECT_EQ(s.status, BondStatus::intact);
}

TEST(BondLaw, NormalForceAboveRcbCrushesTheBond) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = law.initial_state();
  EXPECT_DOUBLE_EQ(law.update(s, p.R_cb / p.k_c, 0.0).f_n, p.R_cb);
  EXPECT_EQ(s.status, BondStatus::intact);
  (void)law.update(s, 1e-9, 0.0);
  EXPECT_EQ(s.status, BondStatus::crushed);
  // Compression goes on with k_c; the crushed contact carries no tension and friction only.
  const double f_n = law.update(s, 1e-6, 0.0).f_n;
  EXPECT_DOUBLE_EQ(f_n, p.k_c * s.u_n);
  s.u_n = 5000.0 / p.k_c;
  EXPECT_NEAR(law.update(s, 0.0, 1e-3).f_s, p.mu * 5000.0, 1e-9);
  s.u_n = 0.0;
  EXPECT_EQ(law.update(s, -1e-6, 0.0).f_n, 0.0);
}

TEST(BondLaw, NoCompressiveFailureWhenRcbIsInfinite) {
  const BondLaw law(paper_dem(1000.0));
  auto s = law.initial_state();
  (void)law.update(s, 1.0, 0.0);  // 1.5e8 N: absurd, but never crushed
  EXPECT_EQ(s.status, BondStatus::intact);
}

TEST(BondLaw, NormalForceChangingWhileSliding) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = at_normal_force(law, 8000.0);
  (void)law.update(s, 0.0, 1e-3);  // break, slide at 0.2 · 8 kN
  ASSERT_NEAR(p.k_s * s.u_s, 1600.0, 1e-9);
  // The normal force halves: the shear force follows the Coulomb limit down in the same update.
  const auto dropped = law.update(s, -4000.0 / p.k_c, 0.0);
  EXPECT_NEAR(dropped.f_n, 4000.0, 1e-9);
  EXPECT_NEAR(dropped.f_s, 800.0, 1e-9);
  // It rises again: the contact sticks; a small slip loads the spring elastically from 800 N.
  (void)law.update(s, 4000.0 / p.k_c, 0.0);
  EXPECT_NEAR(law.update(s, 0.0, 1e-6).f_s, 800.0 + p.k_s * 1e-6, 1e-6);
}

TEST(BondLaw, ShearBreakUnderTensionReleasesTheContact) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  auto s = at_normal_force(law, -1000.0);
  const auto forces = law.update(s, 0.0, 1.01 * p.R_s0 / p.k_s);
  EXPECT_EQ(s.status, BondStatus::broken_shear);
  EXPECT_EQ(forces.f_n, 0.0);
  EXPECT_EQ(forces.f_s, 0.0);
}

TEST(BondLaw, ShortcutBoundsAgreeWithTheEnvelopeEverywhere) {
  // The update decides "elastic or broken" with pow()-free bounds where it can; the decision must be
  // exactly the one the envelope gives, for any n in [0, 1] and any normal force.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const double n : {0.0, 0.216, 0.5, 1.0}) {
    auto p = paper_rod();
    p.n = n;
    const BondLaw law(p);
    for (int i = 0; i < 20000; ++i) {
      const double f_n = -p.R_tb + (p.R_cb + p.R_tb) * unit(rng);
      const double peak = peak_shear_strength(p, f_n);
      const double magnitude = peak * (0.9 + 0.2 * unit(rng));
      auto s = at_normal_force(law, f_n);
      if (s.status != BondStatus::intact) continue;
      (void)law.update(s, 0.0, magnitude / p.k_s);
      const double applied = std::fabs(p.k_s * (magnitude / p.k_s));
      EXPECT_EQ(s.status == BondStatus::broken_shear, applied > peak_shear_strength(p, f_n))
          << "n=" << n << " F_n=" << f_n << " |F_s|=" << magnitude;
    }
  }
}

TEST(BondLaw, UnbondedLawIsCoulombFriction) {
  const BondLaw law(paper_dem(0.0));
  auto s = law.initial_state();
  EXPECT_EQ(s.status, BondStatus::unbonded);
  EXPECT_EQ(law.update(s, -1e-6, 0.0).f_n, 0.0);
  s.u_n = 0.0;
  (void)law.update(s, 1000.0 / 1.5e8, 0.0);
  EXPECT_NEAR(law.update(s, 0.0, 1e-3).f_s, 500.0, 1e-9);
}

TEST(BondLaw, InvalidParametersAreRefused) {
  auto p = paper_rod();
  p.k_c = -1.0;
  EXPECT_THROW(BondLaw{p}, std::invalid_argument);
}

}  // namespace
}  // namespace bondlab::contactlaw
