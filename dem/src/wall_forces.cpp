// The walls' side of a step: each wall's total force, the number of discs touching it and the
// dashpots' sum (for the stress servo's gain, walls.hpp), summed in list order on one thread so
// that the totals do not depend on the thread count. The discs' wall forces themselves are
// computed as each range prepares its discs (step.cpp).
#include "engine_internal.hpp"

namespace bondlab::dem {

using engine_detail::wall_dashpot;

void Engine::sum_wall_forces() {
  // In list order on one thread, so that the totals do not depend on the thread count.
  walls_.force = {0.0, 0.0, 0.0, 0.0};
  walls_.contacts = {0, 0, 0, 0};
  walls_.damping = {0.0, 0.0, 0.0, 0.0};
  if (!walls_.active) return;
  const double beta = s_.contact_damping;
  for (int w = 0; w < 4; ++w) {
    double total = 0.0, damping = 0.0;
    int touching = 0;
    for (std::size_t e = 0; e < near_wall_[w].size(); ++e) {
      if (!wall_touch_[w][e]) continue;
      total += wall_f_[w][e];
      ++touching;
      // The dashpot of the step's wall force (advance_impl), for the servo's gain (StressServo).
      const std::int32_t a = near_wall_[w][e];
      if (beta > 0.0 && p_.inv_mass[a] > 0.0) damping += wall_dashpot(beta, k_wall_, p_.inv_mass[a]);
    }
    walls_.force[w] = total;
    walls_.contacts[w] = touching;
    walls_.damping[w] = damping;
  }
}

}  // namespace bondlab::dem
