#pragma once
// Any loading path of a virtual rod test: a list of segments, each a number of steps and, per
// degree of freedom (normal, shear, rotation), a displacement target reached linearly at the
// segment's end, a force target ramped linearly from the force at its start and then held, or
// nothing (the degree is held where it is). The paper's tests, shear-torsion under a held normal
// force, cyclic shear and shear then tension are all paths (data/rod/paths/).
//
// The driver is generic over the law (the single-contact law, or the DEM's two-disc rod): anything
// with initial_state(specimen), update(State&, ContactKinematics) -> ContactForces,
// rolling_stiffness() and parameters(). Force-controlled degrees are solved each step by a
// Gauss-Seidel Newton iteration on their increments, normal first (the law computes the normal
// force first, then the shear force, then the moment), each with the stiffness of the branch it
// lands on. A force target the contact cannot carry (a shear force beyond the peak, a tension
// after a tensile break) stops the test where it failed: the run records where and why, and the
// samples up to there. A bond failure within a step is located by bisection and its last sample
// before the failure is inserted, as the classic rod tests do.
//
// Conventions: u_n and F_n compression positive; shear u_s and F_s of one sign; rotation θ is the
// relative rotation θ_j − θ_i [rad] and M the moment that resists it [N·m].

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/law.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/contactlaw/test_type.hpp"

namespace bondlab::contactlaw {

enum class Dof : std::uint8_t { normal = 0, shear = 1, rotation = 2 };
inline constexpr std::array<Dof, 3> kDofs{Dof::normal, Dof::shear, Dof::rotation};
[[nodiscard]] std::string_view to_string(Dof dof);

struct DofControl {
  enum class Mode : std::uint8_t { hold, displacement, force };
  Mode mode = Mode::hold;
  double target = 0.0;  // displacement [m, rad] at the segment's end, or force [N, N·m]
};

struct PathSegment {
  std::int64_t steps = 1;
  std::array<DofControl, 3> dof{};  // by Dof
  std::size_t line = 0;             // where the file defines it (for messages)
  [[nodiscard]] const DofControl& operator[](Dof d) const { return dof[static_cast<std::size_t>(d)]; }
  [[nodiscard]] DofControl& operator[](Dof d) { return dof[static_cast<std::size_t>(d)]; }
};

struct RodPath {
  std::string name = "path";
  TestType type = TestType::shear;         // how the rod CSV names it
  double mean_radius = paper::rod_radius;  // r̄ of the contact [m] (the rolling limit μ_r F_n r̄)
  std::uint64_t specimen = 0;              // the bond's identity (strength scatter draws by it)
  std::vector<PathSegment> segments;
};

// One sample of a path: the three displacements and forces, and the bond's status.
struct PathSample {
  double u_n = 0.0, u_s = 0.0, theta = 0.0;
  double f_n = 0.0, f_s = 0.0, moment = 0.0;
  BondStatus status = BondStatus::intact;
  std::size_t segment = 0;
};

struct PathEvent {
  std::size_t sample = 0;  // the last sample before the change
  BondStatus from = BondStatus::intact, to = BondStatus::intact;
};

struct PathRun {
  std::string name;
  TestType type = TestType::shear;
  std::vector<PathSample> samples;
  std::vector<PathEvent> changes;
  std::optional<std::string> stopped;  // why the path ended early (a force the contact could not carry)
};

// The path file (TOML, format "bondlab-path/1"; data/rod/paths/README.md). InputError naming
// file:line:column and the key for anything malformed: a degree controlled twice, an unknown degree,
// a segment without steps, units of the wrong dimension.
[[nodiscard]] RodPath read_path_file(const std::filesystem::path& file);
[[nodiscard]] RodPath parse_path(const std::string& text, const std::string& source);

namespace detail {

// The drive of one step: an increment per degree for the displacement-controlled and held ones, a
// force target for the force-controlled ones.
struct StepDrive {
  std::array<double, 3> increment{};  // [m, m, rad]
  std::array<bool, 3> force_controlled{};
  std::array<double, 3> force_target{};  // [N, N, N·m]
};

inline double force_of(const ContactForces& f, std::size_t d) {
  return d == 0 ? f.f_n : d == 1 ? f.f_s : f.moment;
}

// Runs one step from `state`, solving the force-controlled increments; returns the forces and the
// increments used, and whether every force target was met.
template <class Law>
struct StepSolver {
  const Law& law;
  double mean_radius;
  [[nodiscard]] double stiffness(std::size_t d, double target) const {
    const auto& p = law.parameters();
    if (d == 0) return target >= 0.0 ? p.k_c : p.k_t;
    if (d == 1) return p.k_s;
    return law.rolling_stiffness();
  }
  [[nodiscard]] ContactForces apply(typename Law::State& state, const std::array<double, 3>& du) const {
    return law.update(state, ContactKinematics{du[0], du[1], du[2], mean_radius});
  }
  bool solve(typename Law::State& state, const StepDrive& drive, std::array<double, 3>& du,
             ContactForces& out) const {
    du = drive.increment;
    auto trial = state;
    out = apply(trial, du);
    bool met = true;
    for (int iteration = 0; iteration < 60; ++iteration) {
      met = true;
      for (std::size_t d = 0; d < 3; ++d) {
        if (!drive.force_controlled[d]) continue;
        const double target = drive.force_target[d];
        const double error = target - force_of(out, d);
        if (std::fabs(error) <= 1e-9 * std::max(1.0, std::fabs(target))) continue;
        met = false;
        const double k = stiffness(d, target);
        if (!(k > 0.0)) break;
        du[d] += error / k;
        trial = state;
        out = apply(trial, du);
      }
      if (met) break;
    }
    state = trial;
    return met;
  }
};

}  // namespace detail

template <class Law>
class PathDriver {
 public:
  PathDriver(const Law& law, const RodPath& path) : law_(law), path_(path), solver_{law, path.mean_radius} {}

  [[nodiscard]] PathRun run() const {
    PathRun run;
    run.name = path_.name;
    run.type = path_.type;
    auto state = law_.initial_state(path_.specimen);
    PathSample now;
    now.status = state.status;
    run.samples.push_back(now);
    for (std::size_t s = 0; s < path_.segments.size() && !run.stopped; ++s) segment(run, state, s);
    return run;
  }

 private:
  // The drive of step `k` (1-based) of a segment that started at `start`, towards sample `now`.
  [[nodiscard]] detail::StepDrive drive(const PathSegment& seg, const PathSample& start,
                                        const PathSample& now, double fraction) const {
    detail::StepDrive d;
    const std::array<double, 3> u0{start.u_n, start.u_s, start.theta}, u{now.u_n, now.u_s, now.theta};
    const std::array<double, 3> f0{start.f_n, start.f_s, start.moment};
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& c = seg.dof[i];
      if (c.mode == DofControl::Mode::displacement)
        d.increment[i] = u0[i] + (c.target - u0[i]) * fraction - u[i];
      if (c.mode == DofControl::Mode::force) {
        d.force_controlled[i] = true;
        d.force_target[i] = f0[i] + (c.target - f0[i]) * fraction;
      }
    }
    return d;
  }

  void segment(PathRun& run, typename Law::State& state, std::size_t s) const {
    const auto& seg = path_.segments[s];
    const PathSample start = run.samples.back();
    for (std::int64_t k = 1; k <= seg.steps; ++k) {
      const PathSample before = run.samples.back();
      const double fraction = static_cast<double>(k) / static_cast<double>(seg.steps);
      const double previous = static_cast<double>(k - 1) / static_cast<double>(seg.steps);
      auto trial = state;
      PathSample next;
      const bool met = step(trial, seg, start, before, fraction, s, next);
      if (trial.status != state.status) {
        // Where within the step the bond failed: the last sample before, then the rest of the step.
        const double lo = last_fraction_before_change(state, seg, start, before, previous, fraction, s);
        auto at = state;
        PathSample last;
        (void)step(at, seg, start, before, lo, s, last);
        if (lo > previous) run.samples.push_back(last);
        trial = at;
        const bool rest_met = step(trial, seg, start, last, fraction, s, next);
        run.changes.push_back({run.samples.size() - 1, state.status, trial.status});
        if (!rest_met) {
          run.stopped = cannot_carry(seg, s, k, run.samples.back(), next);
          return;
        }
      } else if (!met) {
        run.stopped = cannot_carry(seg, s, k, before, next);
        return;
      }
      run.samples.push_back(next);
      state = trial;
    }
  }

  // One step to `fraction` of the segment from sample `before`; false when a force target was not met.
  bool step(typename Law::State& state, const PathSegment& seg, const PathSample& start,
            const PathSample& before, double fraction, std::size_t s, PathSample& next) const {
    std::array<double, 3> du{};
    ContactForces f;
    const bool met = solver_.solve(state, drive(seg, start, before, fraction), du, f);
    next = {before.u_n + du[0],
            before.u_s + du[1],
            before.theta + du[2],
            f.f_n,
            f.f_s,
            f.moment,
            state.status,
            s};
    return met;
  }

  // The status changes within the step from `previous` to `fraction` of the segment: the last
  // fraction that keeps it, by bisection.
  [[nodiscard]] double last_fraction_before_change(const typename Law::State& state, const PathSegment& seg,
                                                   const PathSample& start, const PathSample& before,
                                                   double previous, double fraction, std::size_t s) const {
    double lo = previous, hi = fraction;
    for (int k = 0; k < 60 && hi - lo > 1e-15 * std::max(1.0, hi); ++k) {
      const double mid = 0.5 * (lo + hi);
      auto probe = state;
      PathSample ignored;
      (void)step(probe, seg, start, before, mid, s, ignored);
      (probe.status != state.status ? hi : lo) = mid;
    }
    return lo;
  }

  [[nodiscard]] std::string cannot_carry(const PathSegment& seg, std::size_t s, std::int64_t k,
                                         const PathSample& last, const PathSample& reached) const {
    std::string what;
    for (std::size_t i = 0; i < 3; ++i) {
      if (seg.dof[i].mode != DofControl::Mode::force) continue;
      const double f = detail::force_of({reached.f_n, reached.f_s, reached.moment}, i);
      what += (what.empty() ? "" : "; ") + std::string(to_string(kDofs[i])) + " force target " +
              format(seg.dof[i].target) + (i == 2 ? " N*m" : " N") + ", carried " + format(f);
    }
    return "segment " + std::to_string(s + 1) + " (line " + std::to_string(seg.line) + "), step " +
           std::to_string(k) + ": the contact cannot carry the force asked for (" + what + "; status " +
           std::string(to_string(reached.status)) + ", last sample at u_n " + format(last.u_n) + " m, u_s " +
           format(last.u_s) + " m, theta " + format(last.theta) + " rad)";
  }
  // std::to_chars rather than {fmt}: this header is public, and {fmt} is a private dependency of the
  // library. With a precision, general format is the same text as printf's %.6g.
  static std::string format(double v) {
    std::array<char, 32> text{};
    const auto end =
        std::to_chars(text.data(), text.data() + text.size(), v, std::chars_format::general, 6).ptr;
    return {text.data(), end};
  }

  const Law& law_;
  const RodPath& path_;
  detail::StepSolver<Law> solver_;
};

template <class Law>
[[nodiscard]] PathRun run_path(const Law& law, const RodPath& path) {
  return PathDriver<Law>(law, path).run();
}

}  // namespace bondlab::contactlaw
