#pragma once
// Shear-strength envelope of a bonded contact as a function of the normal force F_n
// (compression positive). Paper Eq. 1:
//
//   R_sb = R_sbr = 0                          F_n <= -R_tb
//   R_sb = R_s0,  R_sbr = 0                   -R_tb < F_n <= 0
//   R_sb = R_s0 (1 + m F_n / R_tb)^n          0 < F_n <= R_cb
//   R_sbr = μ F_n
//   R_sb = R_sbr = μ F_n                      R_cb < F_n
//
// Taken literally, Eq. 1 has two defects with the paper's own rod values: the peak jumps at R_cb
// (R_s0(1+R_cb/R_tb)^n = 7.37 kN, μR_cb = 12.8 kN) and, above F_n ≈ 33 kN, the residual μF_n
// exceeds the peak, so breaking the bond would *strengthen* the contact. bondlab's law therefore
// uses the peak R_sb = max(R_s0 (1 + m F_n/R_tb)^n, μ F_n) for an intact bond: cement never makes
// a contact weaker than the bare friction it leaves behind when it breaks. With that cap the
// envelope is continuous at R_cb whenever the crossover lies below R_cb (true for the paper's
// values); where it does not, the remaining drop at R_cb is the crushing of the cement, which the
// law models as a state change anyway. eq1_* give Eq. 1 exactly as printed, for comparison.

#include <cmath>

#include "bondlab/contactlaw/lanes.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::contactlaw {

// Eq. 1 exactly as printed.
[[nodiscard]] inline double eq1_peak(const BondParameters& p, double f_n) {
  if (p.R_tb <= 0.0) return f_n > 0.0 ? p.mu * f_n : 0.0;  // no bond: the envelope is friction
  if (f_n <= -p.R_tb) return 0.0;
  if (f_n <= 0.0) return p.R_s0;
  if (f_n <= p.R_cb) return p.R_s0 * std::pow(1.0 + p.m * f_n / p.R_tb, p.n);
  return p.mu * f_n;
}
[[nodiscard]] inline double eq1_residual(const BondParameters& p, double f_n) {
  return f_n > 0.0 ? p.mu * f_n : 0.0;
}

// R_sbr: what a broken, crushed or unbonded contact can carry in shear (Coulomb, no cohesion),
// written for one contact or for SIMD lanes (lanes.hpp): μF_n for F_n > 0, else 0.
template <class V>
[[nodiscard, gnu::always_inline]] inline V coulomb_residual(const V& mu, const V& f_n) {
  const V zero(0.0);
  return lanes::select(f_n > zero, mu * f_n, zero);
}
[[nodiscard]] inline double residual_shear_strength(const BondParameters& p, double f_n) {
  return coulomb_residual(p.mu, f_n);
}

// R_sb: peak shear strength of an intact bond, Eq. 1 with the friction cap described above.
[[nodiscard]] inline double peak_shear_strength(const BondParameters& p, double f_n) {
  if (p.R_tb <= 0.0 || f_n > p.R_cb) return residual_shear_strength(p, f_n);
  if (f_n <= -p.R_tb) return 0.0;
  if (f_n <= 0.0) return p.R_s0;
  return std::fmax(p.R_s0 * std::pow(1.0 + p.m * f_n / p.R_tb, p.n), p.mu * f_n);
}

// Normal force at which the capped power law meets μ F_n, i.e. above which an intact bond adds
// nothing to friction (infinite if it never does below R_cb). Found by bisection; for reports.
[[nodiscard]] double friction_crossover_force(const BondParameters& p);

}  // namespace bondlab::contactlaw

#include <vector>
namespace bondlab::contactlaw {
struct EnvelopePoint {
  double f_n = 0.0;       // [N]
  double peak = 0.0;      // R_sb [N]
  double residual = 0.0;  // R_sbr [N]
};
// The envelope from -1.25 R_tb to 1.25 R_cb (or to 1.25 × the crossover/40 kN when R_cb is
// infinite), with both sides of each discontinuity (-R_tb, 0, R_cb) as separate points.
[[nodiscard]] std::vector<EnvelopePoint> sample_envelope(const BondParameters& p, int points = 400);
}  // namespace bondlab::contactlaw
