// The DEM with the complete bond model: contact moments in the torque balance (a bonded pair's
// rolling oscillation against its closed form, angular momentum kept), the rolling spring in the
// critical time step, and strength scatter drawn per bond (sample mean and CV within their sampling
// error of the declared distribution, the same draws on any thread count and after a file round
// trip).
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/dem/engine.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/state.hpp"
#include "effect_helpers.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;
constexpr double kRho = 2650.0, kR = 4.0e-3;

using test::effect;

Walls no_walls() {
  Walls w;
  w.active = false;
  return w;
}

// Two touching equal discs, bonded, spinning in opposite senses at ±Ω: the contact point does not
// slip (no shear), the relative rotation θ = θ_j − θ_i oscillates on the rolling spring with
// ω_r² = k_r (1/I + 1/I) = 2k_r/I and amplitude 2Ω/ω_r.
TEST(DemRolling, ABondedPairRollsOnItsRollingSpringAtTheClosedFormFrequency) {
  constexpr double k_r = 50.0, omega = 2.0;
  const cl::ExtendedLaw law(cl::paper_dem(1000.0), {effect("bond_rolling", {{"k_r", k_r}, {"M_b0", 1e4}})});
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR, 0.0, kR, kRho, 1.0);
  p.omega[0] = -omega;
  p.omega[1] = omega;
  EngineSettings s;
  s.adapt_threads = false;
  // The springs are incremental: the first step after bonding adds the spin of the step before
  // (ω Δt), an initial condition off by ω_r Δt relative; a fine step makes that 0.2 %.
  s.time_step_safety = 0.01;
  Engine e(p, no_walls(), law, s);
  ASSERT_EQ(e.bond_contacts(0.0), 1);
  const double inertia = 1.0 / e.particles().inv_inertia[0];
  const double omega_r = std::sqrt(2.0 * k_r / inertia);
  double theta_max = 0.0, first_return = 0.0, spin_sum = 0.0;
  double previous = 0.0;
  for (int step = 0; step < 2000000 && first_return == 0.0; ++step) {
    e.step();
    const double theta = e.particles().theta[1] - e.particles().theta[0];
    theta_max = std::max(theta_max, std::fabs(theta));
    spin_sum = std::max(spin_sum, std::fabs(e.particles().omega[0] + e.particles().omega[1]));
    if (step > 10 && previous > 0.0 && theta <= 0.0) first_return = e.time();
    previous = theta;
  }
  ASSERT_GT(first_return, 0.0) << "the pair never rolled back";
  EXPECT_NEAR(first_return, std::numbers::pi / omega_r, 0.01 * std::numbers::pi / omega_r);
  EXPECT_NEAR(theta_max, 2.0 * omega / omega_r, 0.01 * 2.0 * omega / omega_r);
  EXPECT_LT(spin_sum, 1e-9 * omega) << "the moment acts +M on i and -M on j";
  const auto records = e.contact_records();
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].state.status, cl::BondStatus::intact);
}

// A stiff rolling spring is the stiffest mode: the critical step is 2/√(2k_r/I_min).
TEST(DemRolling, TheRollingSpringBoundsTheCriticalTimeStep) {
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR, 0.0, kR, kRho, 1.0);
  const double inertia = 1.0 / p.inv_inertia[0];
  const double k_r = 1e6;  // ω² = 2k_r/I ≫ 2k_n/m for these discs
  const cl::ExtendedLaw law(cl::paper_dem(1000.0), {effect("bond_rolling", {{"k_r", k_r}})});
  const Engine stiff(p, no_walls(), law, EngineSettings{});
  EXPECT_NEAR(stiff.critical_time_step(), 2.0 / std::sqrt(2.0 * k_r / inertia),
              1e-12 * stiff.critical_time_step());
  const Engine base(p, no_walls(), cl::BondLaw(cl::paper_dem(1000.0)), EngineSettings{});
  EXPECT_GT(base.critical_time_step(), stiff.critical_time_step());
}

// A square lattice of nearly touching discs: every neighbour pair bonds (n² discs, ~2n² bonds).
Particles lattice(int n) {
  Particles p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) p.add(a * 8.0e-3, b * 8.0e-3, 4.0e-3 - 0.02e-3 * u(rng), kRho, 1.0);
  return p;
}

struct Draws {
  std::vector<double> factors;
  double mean = 0.0, cv = 0.0;
};
Draws factors_of(const Engine& e) {
  Draws d;
  for (const auto& c : e.contact_records())
    if (c.state.status == cl::BondStatus::intact) d.factors.push_back(c.state.history[0]);
  const double n = static_cast<double>(d.factors.size());
  for (const double f : d.factors) d.mean += f / n;
  double var = 0.0;
  for (const double f : d.factors) var += (f - d.mean) * (f - d.mean) / (n - 1.0);
  d.cv = std::sqrt(var) / d.mean;
  return d;
}

Draws drawn(const cl::ExtendedLaw& law, int threads) {
  omp_set_num_threads(threads);
  EngineSettings s;
  s.adapt_threads = false;
  Engine e(lattice(48), no_walls(), law, s);
  EXPECT_GT(e.bond_contacts(1e-4), 4000);
  e.run(20);  // the factors are the bonds' own: steps do not change them
  omp_set_num_threads(1);
  return factors_of(e);
}

TEST(DemScatter, DrawnStrengthsFollowTheirDistributionOnAnyThreadCount) {
  struct Case {
    std::vector<std::pair<std::string, double>> values;
    double cv;  // of the declared distribution (mean 1)
  };
  // Weibull modulus 5: cv = √(Γ(1 + 2/5)/Γ(1 + 1/5)² − 1).
  const double weibull_cv = std::sqrt(std::tgamma(1.4) / std::pow(std::tgamma(1.2), 2) - 1.0);
  for (const auto& c : {Case{{{"cv", 0.3}, {"seed", 11.0}}, 0.3},
                        Case{{{"distribution", 1.0}, {"modulus", 5.0}, {"seed", 3.0}}, weibull_cv}}) {
    const cl::ExtendedLaw law(cl::paper_dem(1000.0), {effect("strength_scatter", c.values)});
    const auto one = drawn(law, 1);
    const double n = static_cast<double>(one.factors.size());
    // The sample mean within 4 standard errors of 1; the sample CV within 4 of its standard error
    // (√((κ − 1)/4n) relative, κ ≤ 5 for these two distributions).
    EXPECT_NEAR(one.mean, 1.0, 4.0 * c.cv / std::sqrt(n)) << c.cv;
    EXPECT_NEAR(one.cv, c.cv, 4.0 * c.cv * std::sqrt(4.0 / (4.0 * n))) << c.cv;
    const auto two = drawn(law, 2);
    EXPECT_EQ(one.factors, two.factors) << "the draws depend on the seed and the pair alone";
  }
}

TEST(DemScatter, TheBondsFactorsAndRollingSpringsSurviveASampleFile) {
  const cl::ExtendedLaw law(cl::paper_dem(1000.0),
                            {effect("strength_scatter", {{"cv", 0.3}, {"seed", 5.0}}),
                             effect("rolling_friction", {{"k_r", 300.0}, {"mu_r", 0.1}})});
  Particles p = lattice(12);
  for (std::size_t a = 0; a < p.size(); ++a) p.omega[a] = 3.0 * std::sin(static_cast<double>(a));
  EngineSettings s;
  s.adapt_threads = false;
  Engine e(p, no_walls(), law, s);
  (void)e.bond_contacts(1e-4);
  e.run(50);
  const auto state = capture(e);
  ASSERT_TRUE(state.layout.extended);
  ASSERT_EQ(state.layout.names, std::vector<std::string>{"strength_scatter.factor"});
  const auto back = test::through_sample_file(state, "rolling");
  EXPECT_EQ(back.layout, state.layout);
  ASSERT_EQ(back.contacts.size(), state.contacts.size());
  for (std::size_t k = 0; k < back.contacts.size(); ++k) {
    EXPECT_EQ(back.contacts[k].state, state.contacts[k].state) << k;
    EXPECT_EQ(back.contacts[k].moment, state.contacts[k].moment) << k;
  }
  // Resumed from the file, the run goes on bit for bit.
  Engine resumed = restore_engine(back, law, s);
  e.run(30);
  resumed.run(30);
  EXPECT_EQ(e.particles().omega, resumed.particles().omega);
  EXPECT_EQ(e.particles().x, resumed.particles().x);
  // Another law's effects cannot resume it.
  const cl::ExtendedLaw other(cl::paper_dem(1000.0), {effect("rolling_friction", {{"k_r", 300.0}})});
  EXPECT_THROW((void)restore_engine(back, other, s), std::invalid_argument);
}

}  // namespace
}  // namespace bondlab::dem
