#pragma once
// A rotation test (torsion, shear_torsion) simulated as it was measured: the normal force held at the
// test's normal force, the measured rotation and slip prescribed sample by sample, one increment per
// sample (as contactlaw::simulate_curve does for the classic tests), through any law with a rolling
// direction (contactlaw::rod_path.hpp's step solver holds the normal force). A view (dataset.hpp)
// reads the channel it holds: the shear force or the moment.

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/contactlaw/rod_path.hpp"

namespace bondlab::calibration {

template <class Law>
class RotationSimulation {
 public:
  // std::invalid_argument for a view without its path (a rotation test made by hand, not by the
  // loader or rotation_views): a fit then rejects the step instead of reading past the samples.
  RotationSimulation(const Law& law, const MeasuredTest& view)
      : law_(law), view_(view), solver_{law, bondlab::paper::rod_radius} {
    const auto n = view.size();
    if (view.rotation.slip.size() != n || view.rotation.rotation.size() != n)
      throw std::invalid_argument("rotation test '" + view.id() +
                                  "' has no path (slip and rotation) per sample");
  }

  // The view's channel at every sample.
  [[nodiscard]] std::vector<double> run() const {
    std::vector<double> out;
    out.reserve(view_.size());
    auto state = law_.initial_state();
    for (std::size_t i = 0; i < view_.size(); ++i) out.push_back(step(state, i, 1.0));
    return out;
  }

  // The largest value of the channel before its first drop, refined between the samples around it
  // by bisection (so that it moves continuously with the law's strengths, as LawModel::peak_force
  // asks); nullopt when the channel never drops or carries nothing (a law without moment).
  [[nodiscard]] std::optional<double> peak() const {
    const auto values = run();
    if (values.size() < 2) return std::nullopt;
    const auto top = std::max_element(values.begin(), values.end());
    const auto i = static_cast<std::size_t>(top - values.begin());
    if (!(*top > 0.0) || i + 1 >= values.size()) return std::nullopt;
    auto before = law_.initial_state();
    for (std::size_t k = 0; k <= i; ++k) (void)step(before, k, 1.0);
    const double drop_threshold = values[i] - 0.5 * (values[i] - values[i + 1]);
    double lo = 0.0, hi = 1.0, best = values[i];
    for (int k = 0; k < 40 && hi - lo > 1e-14; ++k) {
      const double mid = 0.5 * (lo + hi);
      auto probe = before;
      const double v = step(probe, i + 1, mid);
      if (v > drop_threshold) {
        lo = mid;
        best = std::max(best, v);
      } else {
        hi = mid;
      }
    }
    return best;
  }

 private:
  // From sample i-1 (or the unloaded start) to `fraction` of the way to sample i.
  double step(typename Law::State& state, std::size_t i, double fraction) const {
    const auto& r = view_.rotation;
    const double slip0 = i == 0 ? 0.0 : r.slip[i - 1];
    const double theta0 = i == 0 ? 0.0 : r.rotation[i - 1];
    contactlaw::detail::StepDrive drive;
    drive.force_controlled = {true, false, false};
    drive.force_target = {view_.normal_force(), 0.0, 0.0};
    drive.increment = {0.0, fraction * (r.slip[i] - slip0), fraction * (r.rotation[i] - theta0)};
    std::array<double, 3> du{};
    contactlaw::ContactForces forces;
    (void)solver_.solve(state, drive, du, forces);
    return view_.is_moment() ? forces.moment : forces.f_s;
  }

  const Law& law_;
  const MeasuredTest& view_;
  contactlaw::detail::StepSolver<Law> solver_;
};

template <class Law>
[[nodiscard]] std::vector<double> simulate_rotation_view(const Law& law, const MeasuredTest& view) {
  return RotationSimulation<Law>(law, view).run();
}

}  // namespace bondlab::calibration
