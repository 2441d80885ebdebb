#include "bondlab/dem/rod_engine.hpp"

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

TwoDiscRod::State TwoDiscRod::initial_state() const {
  State s;
  auto& p = s.engine.particles;
  p.add(0.0, 0.0, radius_, kDensity, 1.0);
  p.add(2.0 * radius_, 0.0, radius_, kDensity, 1.0);  // touching: overlap exactly 0
  p.fix(0);
  p.fix(1);
  s.engine.walls.active = false;
  Engine engine(p, s.engine.walls, law_, settings_);
  (void)engine.bond_contacts(0.0);  // the law's bonded state (unbonded for a law without bond)
  s.engine = capture(engine);
  const auto& contacts = s.engine.contacts;
  s.status = contacts.empty() ? cl::BondStatus::unbonded : contacts.front().state.status;
  return s;
}

cl::ContactForces TwoDiscRod::update(State& s, double du_n, double du_s) const {
  s.u_n += du_n;
  auto& p = s.engine.particles;
  p.x[1] = 2.0 * radius_ - s.u_n;          // overlap rs − d = u_n
  p.omega[1] = -du_s / (radius_ * dt_);   // relative tangential displacement −ω r Δt = du_s
  Engine engine = restore_engine(s.engine, law_, settings_);
  engine.step();
  s.engine = capture(engine);
  p.omega[1] = 0.0;
  const auto& contacts = s.engine.contacts;
  if (contacts.empty()) {  // an open pair without history: the engine dropped it
    s.status = cl::BondStatus::unbonded;
    return {};
  }
  const auto& c = contacts.front();
  s.status = c.state.status;
  return {c.f_n, c.f_s};
}

std::vector<cl::RodTestRun> run_rod_tests_in_dem(const cl::AnyLaw& law, const std::vector<cl::RodTestSpec>& specs) {
  const TwoDiscRod rod(law);
  std::vector<cl::RodTestRun> runs;
  runs.reserve(specs.size());
  for (const auto& spec : specs) runs.push_back(cl::run_rod_test(rod, spec));
  return runs;
}

DriverAgreement compare_drivers(const std::vector<cl::RodTestRun>& a, const std::vector<cl::RodTestRun>& b) {
  DriverAgreement out;
  out.same_samples = a.size() == b.size();
  for (std::size_t t = 0; t < std::min(a.size(), b.size()); ++t) {
    const auto& fa = a[t].curve.force;
    const auto& fb = b[t].curve.force;
    out.same_samples = out.same_samples && fa.size() == fb.size();
    double scale = 0.0;
    for (const double f : fa) scale = std::max(scale, std::fabs(f));
    for (const double f : fb) scale = std::max(scale, std::fabs(f));
    if (!(scale > 0.0)) scale = 1.0;  // an all-zero curve: absolute differences in newtons
    for (std::size_t k = 0; k < std::min(fa.size(), fb.size()); ++k) {
      const double relative = std::fabs(fa[k] - fb[k]) / scale;
      if (relative > out.worst_relative || out.samples == 0) {
        out.worst_relative = relative;
        out.test_id = a[t].curve.test_id;
        out.sample = k;
      }
      ++out.samples;
    }
  }
  return out;
}

}  // namespace bondlab::dem
