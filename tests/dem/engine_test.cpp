// Engine physics on two-disc and cloud problems with analytic or conserved answers.
#include "bondlab/dem/engine.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/state.hpp"
#include "lattice.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;

constexpr double kRho = 2650.0;
using test::closing_walls;
using test::packed_shuffled;
constexpr double kR = 4.0e-3;

cl::BondLaw frictional(double mu = bondlab::paper::dem_mu) {
  auto p = cl::paper_dem(0.0);
  p.mu = mu;
  return cl::BondLaw(p);
}

Walls no_walls() {
  Walls w;
  w.active = false;
  return w;
}

struct Collision {
  double contact_time = 0.0;
  double restitution = 0.0;
};

// Two equal discs approaching head-on at ±v0; measures how long they overlap and the ratio of
// the relative speeds after and before.
Collision collide(const EngineSettings& settings) {
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR + 1e-6, 0.0, kR, kRho, 1.0);
  const double v0 = 0.1;
  p.vx[0] = v0;
  p.vx[1] = -v0;
  Engine e(p, no_walls(), frictional(), settings);
  bool touched = false;
  std::int64_t touching_steps = 0;
  for (int s = 0; s < 200000; ++s) {
    e.step();
    const auto& q = e.particles();
    const bool touching = q.x[1] - q.x[0] < 2.0 * kR;
    if (touching) {
      touched = true;
      ++touching_steps;
    } else if (touched) {
      break;
    }
  }
  const auto& q = e.particles();
  return {static_cast<double>(touching_steps) * e.time_step(), (q.vx[1] - q.vx[0]) / (2.0 * v0)};
}

double omega0() {
  const double m = kRho * std::numbers::pi * kR * kR;
  return std::sqrt(bondlab::paper::dem_k_n / (0.5 * m));
}

TEST(DemEngine, NormalCollisionWithViscousDampingMatchesTheDampedOscillator) {
  EngineSettings s;
  s.time_step = 2e-8;
  s.contact_damping = 0.1;  // ζ
  const auto c = collide(s);
  const double zeta = 0.1;
  const double t_expected = std::numbers::pi / (omega0() * std::sqrt(1.0 - zeta * zeta));
  const double e_expected = std::exp(-zeta * std::numbers::pi / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(c.contact_time, t_expected, 2e-3 * t_expected);
  EXPECT_NEAR(c.restitution, e_expected, 2e-3);
}

TEST(DemEngine, NormalCollisionWithLocalDampingMatchesItsPiecewiseStiffness) {
  EngineSettings s;
  s.time_step = 2e-8;
  s.local_damping = 0.3;  // loading at k(1+α), unloading at k(1−α)
  const auto c = collide(s);
  const double a = 0.3;
  const double t_expected =
      0.5 * std::numbers::pi / omega0() * (1.0 / std::sqrt(1.0 + a) + 1.0 / std::sqrt(1.0 - a));
  EXPECT_NEAR(c.contact_time, t_expected, 2e-3 * t_expected);
  EXPECT_NEAR(c.restitution, std::sqrt((1.0 - a) / (1.0 + a)), 2e-3);
}

TEST(DemEngine, UndampedCollisionIsElastic) {
  EngineSettings s;
  s.time_step = 2e-8;
  const auto c = collide(s);
  EXPECT_NEAR(c.contact_time, std::numbers::pi / omega0(), 2e-3 * std::numbers::pi / omega0());
  EXPECT_NEAR(c.restitution, 1.0, 1e-3);
}

TEST(DemEngine, ObliqueContactSlidesAtMu) {
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR + 1e-7, 0.0, kR, kRho, 1.0);
  p.vx[1] = -0.1;  // normal approach
  p.vy[1] = 1.0;   // fast tangential motion: the contact slides throughout
  EngineSettings s;
  s.time_step = 2e-8;
  Engine e(p, no_walls(), frictional(0.5), s);
  int loaded = 0, at_limit = 0;
  for (int step = 0; step < 20000; ++step) {
    e.step();
    for (const auto& c : e.contact_records()) {
      if (c.f_n <= 0.0) continue;
      ++loaded;
      EXPECT_LE(std::fabs(c.f_s), 0.5 * c.f_n * (1.0 + 1e-12));
      at_limit += std::fabs(std::fabs(c.f_s) - 0.5 * c.f_n) <= 1e-9 * c.f_n;
    }
  }
  ASSERT_GT(loaded, 100);
  EXPECT_EQ(at_limit, loaded);
  EXPECT_LT(e.particles().vy[1], 1.0);                // friction slowed the tangential motion
  EXPECT_GT(std::fabs(e.particles().omega[1]), 0.0);  // and spun the discs
}

// Disc 0 held in place, disc 1 driven at a prescribed velocity; returns the records over time.
struct Driven {
  std::vector<double> f_n, f_s;
  std::vector<cl::BondStatus> status;
};
Driven drive_bonded_pair(double R_tb, double overlap, double vx, double vy, int steps) {
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR - overlap, 0.0, kR, kRho, 1.0);
  p.fix(0);
  p.fix(1);
  p.vx[1] = vx;
  p.vy[1] = vy;
  EngineSettings s;
  s.time_step = 1e-7;
  Engine e(p, no_walls(), cl::BondLaw(cl::paper_dem(R_tb)), s);
  EXPECT_EQ(e.bond_contacts(1e-9), 1);
  Driven d;
  for (int step = 0; step < steps; ++step) {
    e.step();
    const auto records = e.contact_records();
    EXPECT_EQ(records.size(), 1u);
    if (records.empty()) break;
    d.f_n.push_back(records[0].f_n);
    d.f_s.push_back(records[0].f_s);
    d.status.push_back(records[0].state.status);
  }
  return d;
}

TEST(DemEngine, BondedPairBreaksInTensionAtExactlyRtb) {
  const double R_tb = 1000.0, v = 1e-2;  // 1e-9 m per step: 0.15 N per step
  const auto d = drive_bonded_pair(R_tb, 0.0, v, 0.0, 10000);
  double max_tension = 0.0;
  std::size_t broke = d.status.size();
  for (std::size_t k = 0; k < d.status.size(); ++k) {
    if (d.status[k] == cl::BondStatus::intact)
      max_tension = std::max(max_tension, -d.f_n[k]);
    else if (broke == d.status.size())
      broke = k;
  }
  ASSERT_LT(broke, d.status.size());
  EXPECT_EQ(d.status[broke], cl::BondStatus::broken_tension);
  EXPECT_LE(max_tension, R_tb);
  EXPECT_GE(max_tension, R_tb - bondlab::paper::dem_k_n * v * 1e-7 * 1.001);
  EXPECT_EQ(d.f_n[broke], 0.0);
  EXPECT_EQ(d.status.back(), cl::BondStatus::broken_tension);  // stays broken
}

TEST(DemEngine, BondedPairBreaksInShearAtPeakStrengthForItsNormalForce) {
  const double R_tb = 1000.0;
  const double overlap = 2000.0 / bondlab::paper::dem_k_n;  // F_n = 2 kN
  const cl::BondLaw law(cl::paper_dem(R_tb));
  const auto d = drive_bonded_pair(R_tb, overlap, 0.0, 1e-2, 40000);
  double max_shear = 0.0, f_n_at_max = 0.0;
  std::size_t broke = d.status.size();
  for (std::size_t k = 0; k < d.status.size(); ++k) {
    if (d.status[k] == cl::BondStatus::intact) {
      if (std::fabs(d.f_s[k]) > max_shear) {
        max_shear = std::fabs(d.f_s[k]);
        f_n_at_max = d.f_n[k];
      }
    } else if (broke == d.status.size()) {
      broke = k;
    }
  }
  ASSERT_LT(broke, d.status.size());
  EXPECT_EQ(d.status[broke], cl::BondStatus::broken_shear);
  EXPECT_NEAR(f_n_at_max, 2000.0, 10.0);              // the pair's distance grows by u_s²/(2d)
  const double R_sb = law.peak_strength(f_n_at_max);  // Eq. 2: 1.66 R_tb (1 + F_n/R_tb)^0.216
  EXPECT_NEAR(R_sb, 1.66 * R_tb * std::pow(3.0, 0.216), 2.0);
  EXPECT_LE(max_shear, R_sb);
  EXPECT_GE(max_shear, R_sb - 0.2);                                // one step adds k_s·v·Δt = 0.1 N
  EXPECT_NEAR(std::fabs(d.f_s[broke]), 0.5 * d.f_n[broke], 1e-9);  // residual: μ F_n
}

// A cloud of discs on a jittered lattice with random velocities, many collisions.
Particles cloud(int n_side, std::uint64_t seed) {
  Particles p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int a = 0; a < n_side; ++a) {
    for (int b = 0; b < n_side; ++b) {
      const double r = 3.0e-3 + 1.5e-3 * (0.5 + 0.5 * u(rng));
      p.add(a * 9.2e-3 + 1e-4 * u(rng), b * 9.2e-3 + 1e-4 * u(rng), r, kRho, 1.0);
      p.vx.back() = u(rng);
      p.vy.back() = u(rng);
      p.omega.back() = 100.0 * u(rng);
    }
  }
  return p;
}

TEST(DemEngine, MomentumIsConservedWithoutWallsAndDamping) {
  Engine e(cloud(14, 7), no_walls(), frictional(0.5), EngineSettings{});
  const auto momentum = [&] {
    double px = 0.0, py = 0.0, scale = 0.0;
    const auto& p = e.particles();
    for (std::size_t a = 0; a < p.size(); ++a) {
      px += p.vx[a] * p.mass(a);
      py += p.vy[a] * p.mass(a);
      scale += std::hypot(p.vx[a], p.vy[a]) * p.mass(a);
    }
    return std::array<double, 3>{px, py, scale};
  };
  const auto before = momentum();
  e.run(5000);
  const auto after = momentum();
  ASSERT_GT(e.list_builds(), 1);  // discs moved and met new neighbours
  EXPECT_NEAR(after[0], before[0], 1e-12 * before[2]);
  EXPECT_NEAR(after[1], before[1], 1e-12 * before[2]);
  EXPECT_LT(after[2], before[2]);  // friction took energy: collisions did happen
}

TEST(DemEngine, EnergyDriftIsSmallWithoutDamping) {
  // Frictionless, undamped: the only energy is kinetic plus the normal springs.
  EngineSettings s;
  s.time_step_safety = 0.05;
  Engine e(cloud(14, 11), no_walls(), frictional(0.0), s);
  const double e0 = e.kinetic_energy() + e.elastic_energy();
  double worst = 0.0;
  for (int k = 0; k < 40; ++k) {
    e.run(500);
    worst = std::max(worst, std::fabs(e.kinetic_energy() + e.elastic_energy() - e0) / e0);
  }
  EXPECT_LT(worst, 2e-3);
}

// Angular frequency of two bonded discs of radius kR oscillating in one mode (normal: pushed
// together; shear: sliding past each other, which turns them too), from the period of the contact's
// displacement over 20 cycles, corrected for leapfrog's frequency error (its discrete frequency ω_h
// obeys sin(ω_h·h/2) = ω·h/2).
double measured_frequency(bool shear) {
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR, 0.0, kR, kRho, 1.0);
  auto& v = shear ? p.vy : p.vx;
  v[0] = 0.01;  // a few newtons: far below every strength
  v[1] = -0.01;
  EngineSettings s;
  s.time_step_safety = 0.05;
  s.adapt_threads = false;
  Engine e(p, no_walls(), cl::BondLaw(cl::paper_dem(1000.0)), s);
  EXPECT_EQ(e.bond_contacts(1e-9), 1);
  std::vector<double> crossings;  // times where the displacement rises through zero
  double previous = 0.0;
  for (int step = 0; step < 200000 && crossings.size() < 21; ++step) {
    e.step();
    const auto records = e.contact_records();
    const double u = shear ? records.at(0).state.u_s : records.at(0).state.u_n;
    if (previous < 0.0 && u >= 0.0) crossings.push_back(e.time() - e.time_step() * u / (u - previous));
    previous = u;
  }
  EXPECT_EQ(crossings.size(), 21u);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double h = e.time_step();
  return 2.0 / h * std::sin(std::numbers::pi * h / period);
}

// Leapfrog is stable for Δt < 2/ω_max. The two-disc modes, measured: the normal one has
// ω² = 2k_n/m (reduced mass m/2), the shear-rotation one ω² = 6k_s/m (I = m r²/2), and with Table 1's
// stiffnesses the latter is the stiffer. The engine's critical step is 2/ω_max of its smallest
// disc, a step above it is refused and one at it accepted.
TEST(DemEngine, TimeStepAboveCriticalIsRefused) {
  const double m = kRho * std::numbers::pi * kR * kR;
  const double k_normal = std::pow(measured_frequency(false), 2) * m;  // effective stiffness of each mode
  const double k_shear = std::pow(measured_frequency(true), 2) * m;
  std::printf("two-disc modes: normal %.5g N/m (2 k_n = %.5g), shear-rotation %.5g N/m (6 k_s = %.5g)\n",
              k_normal, 2.0 * bondlab::paper::dem_k_n, k_shear, 6.0 * bondlab::paper::dem_k_s);
  // The period over 20 cycles is timed to a small fraction of one step (ω·h = 0.1): 1e-3 is ample.
  EXPECT_NEAR(k_normal, 2.0 * bondlab::paper::dem_k_n, 1e-3 * 2.0 * bondlab::paper::dem_k_n);
  EXPECT_NEAR(k_shear, 6.0 * bondlab::paper::dem_k_s, 1e-3 * 6.0 * bondlab::paper::dem_k_s);
  ASSERT_GT(k_shear, k_normal);

  const Particles discs = cloud(3, 1);
  double m_min = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < discs.size(); ++a) m_min = std::min(m_min, discs.mass(a));
  EngineSettings s;
  const Engine probe(discs, no_walls(), frictional(), s);
  const double critical = probe.critical_time_step();
  const double expected = 2.0 / std::sqrt(k_shear / m_min);
  EXPECT_NEAR(critical, expected, 1e-3 * expected);
  s.time_step = critical * 1.001;
  EXPECT_THROW(Engine(discs, no_walls(), frictional(), s), std::invalid_argument);
  s.time_step = critical;
  EXPECT_NO_THROW(Engine(discs, no_walls(), frictional(), s));
  EXPECT_DOUBLE_EQ(probe.time_step(), 0.2 * critical);  // the default safety factor
}

TEST(DemEngine, ResultsDoNotDependOnTheThreadCount) {
  const auto run = [](int threads) {
    omp_set_num_threads(threads);
    EngineSettings s;
    s.local_damping = 0.2;
    s.adapt_threads = false;  // every step on the team asked for
    Engine e(cloud(50, 3), no_walls(), cl::BondLaw(cl::paper_dem(1000.0)), s);  // 2,500 discs
    e.run(50);
    e.bond_contacts(1e-5);
    e.run(300);
    return e.particles().x;
  };
  const auto one = run(1);
  const auto two = run(2);
  const auto three = run(3);
  omp_set_num_threads(1);
  ASSERT_EQ(one.size(), 2500u);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
}

// Every disc's x, y, ω and v_x, then the four walls' forces: what two runs that must agree bit
// for bit are compared on.
std::vector<double> kinematics_and_wall_forces(const Engine& e) {
  const Particles& p = e.particles();
  std::vector<double> out = p.x;
  for (const auto* field : {&p.y, &p.omega, &p.vx}) out.insert(out.end(), field->begin(), field->end());
  for (int w = 0; w < 4; ++w) out.push_back(e.walls().force[w]);
  return out;
}

// Contact and local damping, gravity, the team fixed, and the SIMD walk (where the processor has
// it and `simd`) at every step, intact bonds and all: the settings under which two walks are
// compared bit for bit.
EngineSettings walk_comparison_settings(bool simd) {
  EngineSettings s;
  s.contact_damping = 0.05;
  s.local_damping = 0.1;
  s.gravity_y = -9.81;
  s.adapt_threads = false;
  s.simd_contacts = simd;
  s.simd_max_intact_share = 1.0;
  return s;
}

// Discs numbered at random (most contacts join two threads' ranges), closing walls that touch
// discs of every range, contact damping and gravity: still bit-identical on 1 to 4 threads.
TEST(DemEngine, ResultsDoNotDependOnTheThreadCountWithWallsAndRandomNumbering) {
  const Particles shuffled = packed_shuffled(48, 5);  // 2,304 discs, 4,512 bonds
  const Walls walls = closing_walls(48, 0.2);
  const auto run = [&](int threads) {
    omp_set_num_threads(threads);
    EngineSettings s;
    s.contact_damping = 0.05;
    s.gravity_y = -9.81;
    s.adapt_threads = false;
    Engine e(shuffled, walls, cl::BondLaw(cl::paper_dem(1000.0)), s);
    e.run(40);
    EXPECT_GT(e.bond_contacts(1e-4), 4000);
    e.run(260);
    return std::pair{kinematics_and_wall_forces(e), e.walls().contacts};
  };
  const auto one = run(1);
  omp_set_num_threads(1);
  for (const int w : {kLeft, kRight, kBottom, kTop}) ASSERT_GT(one.second[w], 10) << "wall " << w;
  for (const int threads : {2, 3, 4}) {
    const auto other = run(threads);
    omp_set_num_threads(1);
    EXPECT_EQ(one.first, other.first) << threads << " threads";
    EXPECT_EQ(one.second, other.second) << threads << " threads";
  }
  // Inside an outer parallel region, with nesting off, the engine asks for 3 threads and gets a
  // team of 1: it runs its ranges one after the other on that thread, then splits for the team.
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  std::pair<std::vector<double>, std::array<int, 4>> nested;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    nested = run(3);
  }
  omp_set_max_active_levels(levels);
  omp_set_num_threads(1);
  EXPECT_EQ(one.first, nested.first);
  EXPECT_EQ(one.second, nested.second);
}

// The tuner switches the team between one thread and OpenMP's during a run (here every step or
// two: probes of one-step windows, no time between them): the run is still bit-identical to the
// one-thread run, bonds, walls and all.
TEST(DemEngine, SwitchingTheTeamMidRunKeepsResultsBitIdentical) {
  const Particles shuffled = packed_shuffled(48, 7);  // 2,304 discs
  const Walls walls = closing_walls(48, 0.2);
  const auto run = [&](int threads, bool adapt) {
    omp_set_num_threads(threads);
    EngineSettings s;
    s.contact_damping = 0.05;
    s.local_damping = 0.1;
    s.adapt_threads = adapt;
    Engine e(shuffled, walls, cl::BondLaw(cl::paper_dem(1000.0)), s);
    e.set_team_tuning({.probe_min_steps = 1, .probe_min_seconds = 0.0, .interval_seconds = 0.0});
    e.run(30);
    EXPECT_GT(e.bond_contacts(1e-4), 4000);
    e.run(200);
    return std::pair{kinematics_and_wall_forces(e), e.team_tuner().probes()};
  };
  const auto one = run(1, false);
  for (const int threads : {2, 3}) {
    const auto switched = run(threads, true);
    omp_set_num_threads(1);
    EXPECT_GT(switched.second, 30) << "the team changed at most " << switched.second << " times";
    EXPECT_EQ(one.first, switched.first) << threads << " threads";
  }
}

// The AVX2 contact kernel (four contacts per lane set, intact bonds on their elastic branches
// included) against the scalar walk: the same positions, spins, wall forces, bond breaks and
// contact states bit for bit, on one and two threads, with bonds that break, contacts that open
// and close, contact and local damping, gravity and closing walls; and on the base law without
// bonds (the frictional contacts of an unbonded sample).
TEST(DemEngine, SimdContactKernelMatchesTheScalarWalkBitForBit) {
  {
    EngineSettings probe;
    if (!Engine(cloud(3, 1), no_walls(), frictional(), probe).simd_contacts_active()) {
      GTEST_SKIP() << "this processor has no AVX2: the scalar walk is the only one";
    }
  }
  const Particles shuffled = packed_shuffled(40, 11);  // 1,600 discs
  const Walls walls = closing_walls(40, 0.6);          // fast enough to break bonds
  const auto run = [&](bool simd, int threads, double r_tb) {
    omp_set_num_threads(threads);
    const EngineSettings s = walk_comparison_settings(simd);
    Engine e(shuffled, walls, cl::BondLaw(cl::paper_dem(r_tb)), s);
    EXPECT_EQ(e.simd_contacts_active(), simd);
    e.run(30);
    e.bond_contacts(1e-4);
    e.run(400);
    std::vector<double> out = kinematics_and_wall_forces(e);
    for (const auto& c : e.contact_records()) {
      out.insert(out.end(), {static_cast<double>(c.i), static_cast<double>(c.j), c.state.u_n, c.state.u_s,
                             static_cast<double>(c.state.status), c.f_n, c.f_s});
    }
    const auto b = e.bond_counts();
    return std::tuple{out, b.broken_tension + b.broken_shear + b.crushed, b.intact};
  };
  for (const double r_tb : {300.0, 0.0}) {
    const auto scalar = run(false, 1, r_tb);
    if (r_tb > 0.0) {
      EXPECT_GT(std::get<1>(scalar), 20) << "bonds broken";
      EXPECT_GT(std::get<2>(scalar), 1000) << "bonds intact";
    }
    for (const int threads : {1, 2}) {
      const auto simd = run(true, threads, r_tb);
      omp_set_num_threads(1);
      EXPECT_EQ(std::get<0>(scalar), std::get<0>(simd)) << "R_tb " << r_tb << ", " << threads << " threads";
      EXPECT_EQ(std::get<1>(scalar), std::get<1>(simd));
      EXPECT_EQ(std::get<2>(scalar), std::get<2>(simd));
    }
  }
}

// Every built-in law (the paper's DEM law unbonded and bonded, the rod law) and the base law
// extended by each built-in effect at its typical values, on the SIMD kernel's setting and off:
// the same bits, bonds that break and all. The base laws run their contacts in AVX2 lanes by the
// law's own rules where the processor has AVX2, and so do the fast laws of strength_scatter and
// rolling_friction (effect_fast_path_test.cpp compares them with the general path); a law with
// any other effect runs the scalar walk either way. The engine names the effect.
TEST(DemEngine, EveryBuiltInLawAndEffectGivesTheSameBitsOnTheSimdAndTheScalarPath) {
  const Particles shuffled = packed_shuffled(24, 13);  // 576 discs
  const Walls walls = closing_walls(24, 0.6);          // fast enough to break bonds
  const auto run = [&](const cl::AnyLaw& law, bool simd) {
    Engine e(shuffled, walls, law, walk_comparison_settings(simd));
    e.run(30);
    e.bond_contacts(1e-4);
    e.run(300);
    std::vector<double> out = kinematics_and_wall_forces(e);
    for (const auto& c : e.contact_records()) {
      out.insert(out.end(), {static_cast<double>(c.i), static_cast<double>(c.j), c.state.u_n, c.state.u_s,
                             static_cast<double>(c.state.status), c.state.slip, c.f_n, c.f_s});
    }
    const auto b = e.bond_counts();
    return std::tuple{out, b.broken_tension + b.broken_shear + b.crushed, e.contact_kernel()};
  };
  omp_set_num_threads(1);
  std::vector<std::pair<std::string, cl::AnyLaw>> laws{
      {"paper-dem R_tb 0", cl::BondLaw(cl::paper_dem(0.0))},
      {"paper-dem R_tb 300 N", cl::BondLaw(cl::paper_dem(300.0))},
      {"paper-rod", cl::BondLaw(cl::paper_rod())}};
  for (const cl::Effect* effect : cl::EffectRegistry::instance().all()) {
    std::vector<double> typical;
    for (const auto& parameter : effect->parameters()) typical.push_back(parameter.typical);
    laws.emplace_back(std::string(effect->name()),
                      cl::ExtendedLaw(cl::paper_dem(300.0), cl::EffectList{{effect, typical}}));
  }
  ASSERT_GE(laws.size(), 3u + 9u) << "the built-in effects are registered";
  for (const auto& [name, law] : laws) {
    const auto scalar = run(law, false);
    const auto simd = run(law, true);
    EXPECT_EQ(std::get<0>(scalar), std::get<0>(simd)) << name;
    EXPECT_EQ(std::get<1>(scalar), std::get<1>(simd)) << name;
    if (name.rfind("paper-dem R_tb 300", 0) == 0) {
      EXPECT_GT(std::get<1>(scalar), 10) << "bonds broken";
    }
    if (std::holds_alternative<cl::ExtendedLaw>(law)) {
      EXPECT_NE(std::get<2>(simd).find("scalar walk"), std::string::npos) << std::get<2>(simd);
      EXPECT_NE(std::get<2>(simd).find(name), std::string::npos) << std::get<2>(simd);
    } else if (Engine(cloud(3, 1), no_walls(), frictional(), walk_comparison_settings(true))
                   .simd_contacts_active()) {
      EXPECT_NE(std::get<2>(simd).find("AVX2 lanes"), std::string::npos) << std::get<2>(simd);
    }
    EXPECT_NE(std::get<2>(scalar).find("scalar walk"), std::string::npos) << std::get<2>(scalar);
  }
}

// A range of more discs than two blocks of the pass (4,096 each) is prepared, walked and
// integrated block by block, each prepared as far ahead as its contacts reach; four threads have
// one block per range. Numbered along the lattice (a block's contacts reach a column ahead) and
// at random (they reach across the whole range), with closing walls, bonds that break, contact
// and local damping and gravity, on the SIMD and the scalar walk: the same bits. Along the lattice
// the bed is larger than a block and its reach, so the SIMD walk keeps its lanes in a ring per
// range and prefetches (a ring one block too small made this test fail).
TEST(DemEngine, BlockedPassGivesTheBitsOfOneBlockPerRange) {
  for (const bool shuffle : {false, true}) {
    const Particles discs = packed_shuffled(96, 13, shuffle);  // 9,216 discs
    const Walls walls = closing_walls(96, 0.6);
    const auto run = [&](int threads, bool simd) {
      omp_set_num_threads(threads);
      const EngineSettings s = walk_comparison_settings(simd);
      Engine e(discs, walls, cl::BondLaw(cl::paper_dem(300.0)), s);
      e.run(30);
      e.bond_contacts(1e-4);
      e.run(150);
      const auto b = e.bond_counts();
      return std::tuple{kinematics_and_wall_forces(e), e.walls().contacts,
                        b.broken_tension + b.broken_shear + b.crushed};
    };
    const auto one = run(1, true);
    omp_set_num_threads(1);
    for (const int w : {kLeft, kRight, kBottom, kTop}) ASSERT_GT(std::get<1>(one)[w], 50) << "wall " << w;
    EXPECT_GT(std::get<2>(one), 20) << "bonds broken";
    for (const auto& [threads, simd] : {std::pair{4, true}, std::pair{1, false}, std::pair{4, false}}) {
      const auto other = run(threads, simd);
      omp_set_num_threads(1);
      EXPECT_EQ(std::get<0>(one), std::get<0>(other))
          << threads << " threads, SIMD " << simd << ", shuffled " << shuffle;
      EXPECT_EQ(std::get<1>(one), std::get<1>(other));
      EXPECT_EQ(std::get<2>(one), std::get<2>(other));
    }
  }
}

// The tuner's choice from measured step times: the team where it is faster, one thread where the
// team is slower (its window cut short) or gains less than its margin, probes again after the
// interval (ever less often while one thread wins) and at once when the team slows down; none
// when OpenMP offers one thread.
TEST(TeamTuner, KeepsTheFasterTeamAndProbesAgain) {
  TeamTuner tuner({.probe_min_steps = 2, .probe_min_seconds = 0.0, .interval_seconds = 1.0});
  EXPECT_EQ(tuner.team_for_step(1), 1);
  const auto steps = [&](int count, double one_seconds, double team_seconds) {
    std::vector<int> teams;
    for (int s = 0; s < count; ++s) {
      const int team = tuner.team_for_step(4);
      teams.push_back(team);
      tuner.record(team, team == 1 ? one_seconds : team_seconds);
    }
    return teams;
  };
  using Teams = std::vector<int>;
  EXPECT_EQ(steps(10, 1.0e-3, 0.5e-3), (Teams{1, 1, 4, 4, 4, 4, 1, 1, 4, 4}));  // one, team, team, one
  EXPECT_EQ(tuner.probes(), 1);
  EXPECT_EQ(tuner.chosen(), 4);
  EXPECT_DOUBLE_EQ(tuner.team_step_seconds(), 0.5e-3);
  EXPECT_DOUBLE_EQ(tuner.one_thread_step_seconds(), 1.0e-3);
  tuner.record(4, 1.5);  // beyond the interval: the next step probes again
  // The team is now twice as slow (another process took a core): its first window is cut short.
  EXPECT_EQ(steps(8, 1.0e-3, 2.0e-3), (Teams{1, 1, 4, 1, 1, 1, 1, 1}));
  EXPECT_EQ(tuner.chosen(), 1);
  EXPECT_EQ(tuner.probes(), 2);
  tuner.record(1, 1.0);
  // Faster by less than the margin: one thread stays, and the next probe waits twice as long.
  EXPECT_EQ(steps(8, 1.0e-3, 0.97e-3), (Teams{1, 1, 4, 4, 4, 4, 1, 1}));
  EXPECT_EQ(tuner.chosen(), 1);
  EXPECT_EQ(tuner.probes(), 3);
  tuner.record(1, 1.5);
  EXPECT_EQ(steps(3, 1.0e-3, 0.5e-3), (Teams{1, 1, 1}));  // 1.5 s of the 2 s: no probe yet
  tuner.record(1, 1.0);
  EXPECT_EQ(steps(10, 1.0e-3, 0.5e-3), (Teams{1, 1, 4, 4, 4, 4, 1, 1, 4, 4}));
  EXPECT_EQ(tuner.chosen(), 4);
  // On the team, steps well slower than the probe measured start a probe at once.
  EXPECT_EQ(steps(8, 1.0e-3, 0.8e-3), (Teams{4, 4, 1, 1, 4, 4, 4, 4}));
  EXPECT_EQ(tuner.probes(), 4);          // the fifth is under way
  EXPECT_EQ(tuner.team_for_step(1), 1);  // OpenMP offers one thread: nothing to probe
  EXPECT_EQ(tuner.team_for_step(2), 1);  // a new offer starts a probe on one thread
}

// A team faster than one thread in one of its windows only loses the probe, though its mean
// step (0.85 ms against 1 ms) would have won it: on a loaded machine one lucky window is noise.
TEST(TeamTuner, KeepsOneThreadWhenTheTeamWinsOneWindowOnly) {
  TeamTuner tuner({.probe_min_steps = 1, .probe_min_seconds = 0.0, .interval_seconds = 1.0});
  const double step_seconds[] = {1.0e-3, 0.5e-3, 1.2e-3, 1.0e-3};  // one, team, team, one
  for (int s = 0; s < 4; ++s) {
    const int team = tuner.team_for_step(2);
    EXPECT_EQ(team, s == 0 || s == 3 ? 1 : 2) << "step " << s;
    tuner.record(team, step_seconds[s]);
  }
  EXPECT_EQ(tuner.probes(), 1);
  EXPECT_EQ(tuner.chosen(), 1);
  EXPECT_DOUBLE_EQ(tuner.team_step_seconds(), 0.85e-3);
}

// Renumbering the discs of a state changes nothing physical: the same run from both numberings
// ends at the same positions, to round-off (the sums run in another order).
TEST(DemEngine, SpatialRenumberingKeepsThePhysics) {
  const Particles shuffled = packed_shuffled(30, 9);  // 900 discs, 1,740 bonds
  EngineSettings s;
  s.local_damping = 0.3;
  Engine e(shuffled, no_walls(), cl::BondLaw(cl::paper_dem(1000.0)), s);
  e.run(20);
  e.bond_contacts(1e-4);
  e.run(100);
  const EngineState state = capture(e);
  const EngineState sorted = spatially_ordered(state);
  ASSERT_EQ(sorted.particles.size(), state.particles.size());
  ASSERT_EQ(sorted.contacts.size(), state.contacts.size());
  ASSERT_GT(e.bond_counts().intact, 1500);
  // Neighbours now have nearby numbers: a strip holds about 30 discs here.
  std::int64_t spread = 0, spread_before = 0;
  for (const auto& c : sorted.contacts) spread = std::max<std::int64_t>(spread, c.j - c.i);
  for (const auto& c : state.contacts) spread_before = std::max<std::int64_t>(spread_before, c.j - c.i);
  EXPECT_LT(spread, 100);
  EXPECT_GT(spread_before, 300);
  for (std::size_t k = 1; k < sorted.contacts.size(); ++k) {
    const auto& a = sorted.contacts[k - 1];
    const auto& b = sorted.contacts[k];
    ASSERT_LT(a.i, a.j);
    ASSERT_TRUE(a.i < b.i || (a.i == b.i && a.j < b.j));
  }
  Engine from_state = restore_engine(state, e.law(), s);
  Engine from_sorted = restore_engine(sorted, e.law(), s);
  from_state.run(400);
  from_sorted.run(400);
  EXPECT_EQ(from_state.bond_counts().intact, from_sorted.bond_counts().intact);
  // Match each disc by its (unique) initial position.
  std::map<std::pair<double, double>, std::size_t> where;
  for (std::size_t a = 0; a < sorted.particles.size(); ++a)
    where[{sorted.particles.x[a], sorted.particles.y[a]}] = a;
  double worst = 0.0;
  for (std::size_t a = 0; a < state.particles.size(); ++a) {
    const auto found = where.find({state.particles.x[a], state.particles.y[a]});
    ASSERT_NE(found, where.end());
    const std::size_t b = found->second;
    worst = std::max({worst, std::fabs(from_state.particles().x[a] - from_sorted.particles().x[b]),
                      std::fabs(from_state.particles().y[a] - from_sorted.particles().y[b])});
  }
  EXPECT_LT(worst, 1e-12);  // metres: round-off only
}

TEST(DemEngine, RestoreRefusesContactsThatDoNotJoinTwoDiscs) {
  Particles p;
  p.add(0.0, 0.0, kR, kRho, 1.0);
  p.add(2.0 * kR, 0.0, kR, kRho, 1.0);
  Engine e(p, no_walls(), frictional(), EngineSettings{});
  const auto record = [](std::int32_t i, std::int32_t j) {
    ContactRecord c;
    c.i = i;
    c.j = j;
    return c;
  };
  EXPECT_NO_THROW(e.restore({record(0, 1)}, BondCounts{}, 0.0, 0));
  EXPECT_THROW(e.restore({record(1, 0)}, BondCounts{}, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(e.restore({record(0, 2)}, BondCounts{}, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(e.restore({record(-1, 1)}, BondCounts{}, 0.0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace bondlab::dem
