#include "bondlab/contactlaw/bond_law.hpp"

#include <limits>

namespace bondlab::contactlaw {

template class Law<NoEffects>;

std::string_view to_string(BondStatus status) {
  switch (status) {
    case BondStatus::intact: return "intact";
    case BondStatus::broken_tension: return "broken_tension";
    case BondStatus::broken_shear: return "broken_shear";
    case BondStatus::crushed: return "crushed";
    case BondStatus::unbonded: return "unbonded";
  }
  return "unknown";
}

double friction_crossover_force(const BondParameters& p) {
  const auto bonded_peak = [&](double f_n) { return p.R_s0 * std::pow(1.0 + p.m * f_n / p.R_tb, p.n); };
  const double limit = std::isfinite(p.R_cb) ? p.R_cb : 1e12;
  if (p.R_tb <= 0.0 || p.mu <= 0.0 || bonded_peak(limit) > p.mu * limit) {
    return std::numeric_limits<double>::infinity();
  }
  // bonded_peak - μF_n is positive at 0 and non-positive at `limit`; it is concave, so one root.
  double lo = 0.0;
  double hi = limit;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (bonded_peak(mid) > p.mu * mid ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace bondlab::contactlaw
