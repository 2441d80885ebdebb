#pragma once
// Virtual bonded-rod tests (paper Section 2): one contact driven along a displacement-controlled
// path — tension, compression, or shear under a held normal force of either sign. The runner is
// generic over the law (anything with State, initial_state(), parameters() and
// update(State&, du_n, du_s) -> ContactForces, whose State has a `status`), so the base law and
// laws extended by effects run through the same code.
//
// Failure points are located exactly: when the bond's status changes within an increment, the
// increment is bisected and the last sample before the change is inserted into the curve, so the
// curve's peak equals the law's strength (to ~1e-15) instead of missing it by up to k·Δu.

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/test_type.hpp"

namespace bondlab::contactlaw {

struct RodTestSpec {
  std::string test_id;
  TestType type = TestType::shear;
  double normal_force = 0.0;      // held during a shear test [N], compression positive
  double max_displacement = 0.0;  // [m], > 0
  double increment = 0.0;         // [m], > 0
};

// One force–displacement curve in the rod CSV contract: displacement is a positive magnitude along
// the loading direction, force is positive when it resists the loading.
struct RodCurve {
  std::string test_id;
  TestType type = TestType::shear;
  double normal_force = 0.0;         // [N]
  std::vector<double> displacement;  // [m], non-decreasing
  std::vector<double> force;         // [N]
};

struct StatusChange {
  std::size_t sample = 0;     // index of the last sample before the change
  double displacement = 0.0;  // [m]
  double force = 0.0;         // [N], the force the bond carried when it failed
  BondStatus from = BondStatus::intact;
  BondStatus to = BondStatus::intact;
};

struct RodTestRun {
  RodCurve curve;
  std::vector<StatusChange> changes;
  // Shear under a tensile normal force: once the bond is gone the tension cannot be held and the
  // rods separate; this records the displacement where that happened.
  std::optional<double> separated_at;
};

struct RodTestSummary {
  std::string test_id;
  TestType type = TestType::shear;
  double normal_force = 0.0;          // [N]
  double stiffness = 0.0;             // initial slope [N/m]
  double peak_force = 0.0;            // failure force, or the maximum force if it did not fail [N]
  double peak_displacement = 0.0;     // [m]
  double residual_force = 0.0;        // median force over the last 10 % of the post-peak path [N]
  std::optional<BondStatus> failure;  // how the bond failed, if it did
};

namespace detail {
void check_spec(const RodTestSpec& spec);
[[nodiscard]] inline double force_along(TestType type, const ContactForces& f) {
  switch (type) {
    case TestType::tension: return 0.0 - f.f_n;  // 0 - x, so an unloaded rod reads +0, not -0
    case TestType::compression: return f.f_n;
    case TestType::shear: return f.f_s;
    case TestType::shear_torsion: return f.f_s;
    case TestType::torsion: return f.moment;
  }
  return 0.0;
}
}  // namespace detail

namespace detail {
// Moves one contact along a rod-test path: opening (tension), closure (compression) or slip
// (shear) under a held normal force. Holding the force is a Newton iteration on the normal
// displacement with the stiffness of the branch it lands on; the base law converges in one step,
// a law whose normal response couples to shear (dilatancy, say) in a few.
template <class Law>
class RodPathDriver {
 public:
  using State = typename Law::State;
  RodPathDriver(const Law& law, TestType type, double normal_force)
      : law_(law),
        type_(type),
        target_(type == TestType::shear ? normal_force : 0.0),
        tolerance_(1e-9 * std::max(1.0, std::fabs(target_))) {}

  // Initial state with the held normal force applied, and the forces it carries.
  [[nodiscard]] State start(ContactForces& forces) const {
    State state = law_.initial_state();
    forces = type_ == TestType::shear && target_ != 0.0 ? step(state, 0.0) : ContactForces{};
    return state;
  }

  ContactForces step(State& state, double du) const {
    switch (type_) {
      case TestType::tension: return law_.update(state, -du, 0.0);
      case TestType::compression: return law_.update(state, du, 0.0);
      case TestType::shear: break;
      case TestType::torsion:
      case TestType::shear_torsion: break;  // refused by check_spec: rotation tests are paths (rod_path.hpp)
    }
    if (target_ == 0.0) return law_.update(state, 0.0, du);
    const auto& p = law_.parameters();
    double du_n = 0.0;
    const State before = state;  // each Newton trial starts from it (one copy when none is needed)
    ContactForces out = law_.update(state, du_n, du);
    for (int iteration = 0; iteration < 20 && std::fabs(out.f_n - target_) > tolerance_; ++iteration) {
      if (cannot_hold(state, out)) break;
      du_n += (target_ - out.f_n) / (target_ >= 0.0 ? p.k_c : p.k_t);
      state = before;
      out = law_.update(state, du_n, du);
    }
    return out;
  }

  // A held tension that the contact can no longer carry: the rods have separated.
  [[nodiscard]] bool cannot_hold(const State& state, const ContactForces& forces) const {
    return target_ < 0.0 && forces.f_n >= 0.0 && !is_bonded(state.status);
  }

 private:
  const Law& law_;
  TestType type_;
  double target_;
  double tolerance_;
};
}  // namespace detail

template <class Law>
[[nodiscard]] RodTestRun run_rod_test(const Law& law, const RodTestSpec& spec) {
  detail::check_spec(spec);
  const detail::RodPathDriver<Law> driver(law, spec.type, spec.normal_force);
  RodTestRun run;
  run.curve.test_id = spec.test_id;
  run.curve.type = spec.type;
  run.curve.normal_force = spec.type == TestType::shear ? spec.normal_force : 0.0;

  ContactForces forces{};
  auto state = driver.start(forces);
  if (driver.cannot_hold(state, forces)) run.separated_at = 0.0;
  run.curve.displacement.push_back(0.0);
  run.curve.force.push_back(detail::force_along(spec.type, forces));

  const auto steps = static_cast<std::size_t>(std::ceil(spec.max_displacement / spec.increment - 1e-9));
  double u_previous = 0.0;
  for (std::size_t i = 1; i <= steps; ++i) {
    const double u = std::min(static_cast<double>(i) * spec.increment, spec.max_displacement);
    const double du = u - u_previous;
    auto trial = state;
    forces = driver.step(trial, du);
    if (trial.status != state.status) {
      // Bisect the increment for the last fraction that leaves the status unchanged.
      double lo = 0.0;
      double hi = 1.0;
      for (int k = 0; k < 60 && hi - lo > 1e-15; ++k) {
        const double mid = 0.5 * (lo + hi);
        auto probe = state;
        (void)driver.step(probe, mid * du);
        (probe.status != state.status ? hi : lo) = mid;
      }
      auto before = state;
      const ContactForces at_failure = driver.step(before, lo * du);
      const double u_failure = u_previous + lo * du;
      if (lo > 0.0) {
        run.curve.displacement.push_back(u_failure);
        run.curve.force.push_back(detail::force_along(spec.type, at_failure));
      }
      trial = before;
      forces = driver.step(trial, (1.0 - lo) * du);
      run.changes.push_back({run.curve.displacement.size() - 1, u_failure,
                             detail::force_along(spec.type, at_failure), state.status, trial.status});
    }
    state = trial;
    if (!run.separated_at && driver.cannot_hold(state, forces)) run.separated_at = u;
    run.curve.displacement.push_back(u);
    run.curve.force.push_back(detail::force_along(spec.type, forces));
    u_previous = u;
  }
  return run;
}

// Drives the law through the given displacement samples (non-decreasing, >= 0; the path starts
// from zero load at displacement 0) and returns the force at each sample — the model curve at the
// measured displacements, as the fitter needs it. A shear test holds `normal_force` as
// run_rod_test does. No failure bisection: each sample is one increment.
template <class Law>
[[nodiscard]] std::vector<double> simulate_curve(const Law& law, TestType type, double normal_force,
                                                 const std::vector<double>& displacements) {
  const detail::RodPathDriver<Law> driver(law, type, normal_force);
  ContactForces ignored{};
  auto state = driver.start(ignored);
  std::vector<double> forces;
  forces.reserve(displacements.size());
  double u_previous = 0.0;
  for (const double u : displacements) {
    forces.push_back(detail::force_along(type, driver.step(state, u - u_previous)));
    u_previous = u;
  }
  return forces;
}

[[nodiscard]] RodTestSummary summarize(const RodTestRun& run);
// Summary of a curve without status information (a measured curve): the peak is the maximum force.
[[nodiscard]] RodTestSummary summarize(const RodCurve& curve);

// The paper's suite (Section 2): one tension test, one compression test and shear tests at
// F_n = 0, 2, 4, 6, 8 kN. Maximum displacements are scaled to the law so that every failure and a
// stretch of the post-failure response is on the curve; `samples` increments per test.
[[nodiscard]] std::vector<RodTestSpec> paper_suite(const BondParameters& p, int samples = 500);

// One test of the suite's type (its id the type's initial + "1"), scaled as the suite scales it unless
// told otherwise: a normal force (shear only; InputError for the other types), a maximum displacement,
// an increment (default: the maximum displacement over `samples`).
struct SingleTestRequest {
  TestType type = TestType::shear;
  std::optional<double> normal_force, max_displacement, increment;
};
[[nodiscard]] RodTestSpec single_test_spec(const BondParameters& p, const SingleTestRequest& request,
                                           int samples = 500);

}  // namespace bondlab::contactlaw
