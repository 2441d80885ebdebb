#include "bondlab/dem/rod_engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

namespace {
constexpr double kDensity = 2650.0;  // irrelevant (the discs are fixed), but a disc needs a mass
}

TwoDiscRod::TwoDiscRod(cl::AnyLaw law, double radius) : law_(std::move(law)), radius_(radius) {
  settings_.skin = 1.0e-3;  // far more than any rod test opens: the pair stays in the list
  // The engine's time step: only its value matters (it scales the spin that makes Δu_s).
  dt_ = Engine(initial_state().engine.particles, initial_state().engine.walls, law_, settings_).time_step();
}

TwoDiscRod::State TwoDiscRod::initial_state(std::uint64_t specimen) const {
  State s;
  auto& p = s.engine.particles;
  p.add(0.0, 0.0, radius_, kDensity, 1.0);
  p.add(2.0 * radius_, 0.0, radius_, kDensity, 1.0);  // touching: overlap exactly 0
  p.fix(0);
  p.fix(1);
  s.engine.walls.active = false;
  Engine engine(p, s.engine.walls, law_, settings_);
  // The law's bonded state (unbonded for a law without bond); the pair (0, 1)'s key is 1, so the
  // offset gives the bond the specimen's identity.
  (void)engine.bond_contacts(0.0, specimen - 1);
  s.engine = capture(engine);
  const auto& contacts = s.engine.contacts;
  s.status = contacts.empty() ? cl::BondStatus::unbonded : contacts.front().state.status;
  return s;
}

cl::ContactForces TwoDiscRod::update(State& s, const cl::ContactKinematics& k) const {
  s.u_n += k.du_n;
  auto& p = s.engine.particles;
  p.x[1] = 2.0 * radius_ - s.u_n;  // overlap rs − d = u_n
  p.y[1] = 0.0;
  // Relative rotation (ω_j − ω_i) Δt = Δθ, and tangential displacement (v_y − ω_j r) Δt = Δu_s.
  p.omega[1] = k.dtheta / dt_;
  p.vy[1] = (k.du_s + p.omega[1] * radius_ * dt_) / dt_;
  Engine engine = restore_engine(s.engine, law_, settings_);
  engine.step();
  s.engine = capture(engine);
  p.omega[1] = 0.0;
  p.vy[1] = 0.0;
  const auto& contacts = s.engine.contacts;
  if (contacts.empty()) {  // an open pair without history: the engine dropped it
    s.status = cl::BondStatus::unbonded;
    return {};
  }
  const auto& c = contacts.front();
  s.status = c.state.status;
  return {c.f_n, c.f_s, c.moment};
}

std::vector<cl::RodTestRun> run_rod_tests_in_dem(const cl::AnyLaw& law,
                                                 const std::vector<cl::RodTestSpec>& specs) {
  const TwoDiscRod rod(law);
  std::vector<cl::RodTestRun> runs;
  runs.reserve(specs.size());
  for (const auto& spec : specs) runs.push_back(cl::run_rod_test(rod, spec));
  return runs;
}

DriverAgreement compare_drivers(const std::vector<cl::RodTestRun>& a, const std::vector<cl::RodTestRun>& b) {
  DriverAgreement out;
  const auto inconsistent = [&](const std::string& test, const std::string& why) {
    if (out.consistent) out.inconsistency = test + ": " + why;
    out.consistent = false;
  };
  if (a.size() != b.size()) inconsistent("", "different numbers of tests");
  for (std::size_t t = 0; t < std::min(a.size(), b.size()); ++t) {
    const auto& ca = a[t].curve;
    const auto& cb = b[t].curve;
    if (ca.displacement.empty() || cb.displacement.empty()) {
      if (ca.displacement.size() != cb.displacement.size()) inconsistent(ca.test_id, "one curve is empty");
      continue;
    }
    const double u_max = std::max(ca.displacement.back(), cb.displacement.back());
    const double same_place = 1e-12 * u_max, near_failure = 1e-9 * u_max;
    if (a[t].changes.size() != b[t].changes.size()) {
      inconsistent(ca.test_id, "different numbers of status changes");
    } else {
      for (std::size_t c = 0; c < a[t].changes.size(); ++c) {
        const auto& x = a[t].changes[c];
        const auto& y = b[t].changes[c];
        if (x.to != y.to || std::fabs(x.displacement - y.displacement) > near_failure) {
          inconsistent(ca.test_id, "a status change differs (" + std::string(cl::to_string(x.to)) + " at " +
                                       std::to_string(x.displacement) + " m vs " +
                                       std::string(cl::to_string(y.to)) + " at " +
                                       std::to_string(y.displacement) + " m)");
        }
      }
    }
    const auto at_failure = [&](double u) {
      for (const auto* run : {&a[t], &b[t]}) {
        for (const auto& change : run->changes) {
          if (std::fabs(u - change.displacement) <= near_failure) return true;
        }
      }
      return false;
    };
    double scale = 0.0;
    for (const double f : ca.force) scale = std::max(scale, std::fabs(f));
    for (const double f : cb.force) scale = std::max(scale, std::fabs(f));
    if (!(scale > 0.0)) scale = 1.0;  // an all-zero curve: absolute differences in newtons
    std::size_t k_b = 0;              // both curves are sorted by displacement
    for (std::size_t k = 0; k < ca.displacement.size(); ++k) {
      const double u = ca.displacement[k];
      if (at_failure(u)) {
        ++out.at_failure;
        continue;
      }
      while (k_b < cb.displacement.size() && cb.displacement[k_b] < u - same_place) ++k_b;
      if (k_b == cb.displacement.size() || cb.displacement[k_b] > u + same_place) {
        inconsistent(ca.test_id,
                     "sample " + std::to_string(k) + " has no partner at " + std::to_string(u) + " m");
        continue;
      }
      const double relative = std::fabs(ca.force[k] - cb.force[k_b]) / scale;
      if (relative > out.worst_relative || out.samples == 0) {
        out.worst_relative = relative;
        out.test_id = ca.test_id;
        out.sample = k;
      }
      ++out.samples;
    }
  }
  return out;
}

std::string describe(const DriverAgreement& agreement, double required) {
  return fmt::format(
      "DEM engine (two discs) vs rod driver: largest force difference {:.3g} of the test's force scale ({}, "
      "sample {}; {} samples compared, {} at failure points not compared; required <= {:.0e})",
      agreement.worst_relative, agreement.test_id, agreement.sample, agreement.samples, agreement.at_failure,
      required);
}

}  // namespace bondlab::dem
