#include "bondlab/contactlaw/envelope.hpp"

#include <algorithm>
#include <cmath>

namespace bondlab::contactlaw {

std::vector<EnvelopePoint> sample_envelope(const BondParameters& p, int points) {
  const double crossover = friction_crossover_force(p);
  double upper = std::isfinite(p.R_cb) ? 1.25 * p.R_cb : (std::isfinite(crossover) ? 1.25 * crossover : 40e3);
  if (!(upper > 0.0)) upper = 40e3;
  const double lower = p.R_tb > 0.0 ? -1.25 * p.R_tb : -0.05 * upper;
  std::vector<double> forces;
  for (int i = 0; i <= points; ++i) forces.push_back(lower + (upper - lower) * i / points);
  // Both sides of every jump, so plots draw vertical edges where the envelope is discontinuous.
  for (const double edge : {-p.R_tb, 0.0, p.R_cb}) {
    if (!std::isfinite(edge) || edge < lower || edge > upper) continue;
    forces.push_back(edge);
    forces.push_back(std::nextafter(edge, 2.0 * upper));
  }
  std::sort(forces.begin(), forces.end());
  forces.erase(std::unique(forces.begin(), forces.end()), forces.end());
  std::vector<EnvelopePoint> out;
  out.reserve(forces.size());
  for (const double f_n : forces)
    out.push_back({f_n, peak_shear_strength(p, f_n), residual_shear_strength(p, f_n)});
  return out;
}

}  // namespace bondlab::contactlaw
