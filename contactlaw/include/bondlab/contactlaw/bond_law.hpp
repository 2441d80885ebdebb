#pragma once
// The bond contact law (paper Section 3.1, Fig. 10) as a pure, value-semantic object.
//
//   normal   — intact bond: linear k_t in tension, k_c in compression; breaks for good when the
//              tensile force exceeds R_tb, is crushed when the compressive force exceeds R_cb.
//              A broken, crushed or unbonded contact carries compression k_c·u_n only, no tension.
//   shear    — intact bond: elastic k_s until |F_s| exceeds R_sb(F_n); it then drops to
//              R_sbr(F_n) (μF_n for F_n > 0, zero otherwise) and the contact slides (Coulomb).
//              Any contact whose bond is gone obeys |F_s| <= μ·max(F_n, 0).
//
// Choices where the paper is silent (a DEM practitioner's defaults, as in PFC's parallel/contact
// bonds and LAMMPS GRANULAR's history-based tangential model):
//   * The shear spring is incremental: F_s += k_s·Δu_s, then projected onto the admissible set.
//     When the bond breaks, the elastic shear displacement is *not* kept: the spring is reset to
//     the residual force sign(F_s)·R_sbr, so unloading after a break starts from the residual and
//     reversal needs only 2R_sbr/k_s to slide the other way. The lost part is plastic slip.
//   * A normal force that changes while sliding moves the Coulomb limit with it: if F_n drops,
//     F_s is cut back to μF_n in the same update; if F_n rises, the contact sticks and the next
//     shear increments load the spring elastically from the current force.
//   * The normal response is evaluated first, so a bond that breaks in tension or is crushed
//     within an increment is already broken when that increment's shear force is checked.
//   * A bond that breaks in shear while its normal force is tensile (-R_tb < F_n <= 0) can no
//     longer carry that tension: the update returns F_n = 0 and F_s = 0 (the grains separate).
//   * When the contact opens (u_n <= 0 with no bond) both forces are zero and the spring resets.
//   * Unloading and reloading below the strengths are elastic along the same line: no
//     dissipation, no damage. Crushing does not change k_c (the paper's Section 3.1 choice).
//
// The update is inline and branch-light: the DEM calls it at every contact of every step. The
// power law of Eq. 1 is evaluated only when |F_s| lies between two cheap bounds of R_sb.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::contactlaw {

enum class BondStatus : std::uint8_t {
  intact = 0,
  broken_tension = 1,
  broken_shear = 2,
  crushed = 3,
  unbonded = 4,  // never bonded (R_tb = 0, or a contact formed after bonding)
};
[[nodiscard]] std::string_view to_string(BondStatus status);
[[nodiscard]] inline bool is_bonded(BondStatus status) { return status == BondStatus::intact; }

// Per-contact state: 16 bytes of history plus the status.
struct BondState {
  double u_n = 0.0;  // normal displacement, compression positive [m] (overlap in the DEM)
  double f_s = 0.0;  // shear force carried by the incremental shear spring [N]
  BondStatus status = BondStatus::intact;

  friend bool operator==(const BondState&, const BondState&) = default;
};

struct ContactForces {
  double f_n = 0.0;  // normal force, compression positive [N]
  double f_s = 0.0;  // shear force [N], same sign convention as the shear displacement
};

class BondLaw {
 public:
  using State = BondState;

  BondLaw() = default;
  explicit BondLaw(const BondParameters& parameters);  // validates; throws std::invalid_argument

  [[nodiscard]] const BondParameters& parameters() const noexcept { return p_; }

  // A fresh contact with normal displacement u_n: bonded if the law has a bond (R_tb > 0).
  [[nodiscard]] BondState bonded_state(double u_n = 0.0) const noexcept {
    return {u_n, 0.0, p_.R_tb > 0.0 ? BondStatus::intact : BondStatus::unbonded};
  }
  [[nodiscard]] BondState unbonded_state(double u_n = 0.0) const noexcept {
    return {u_n, 0.0, BondStatus::unbonded};
  }
  [[nodiscard]] BondState initial_state() const noexcept { return bonded_state(0.0); }

  [[nodiscard]] double peak_strength(double f_n) const { return peak_shear_strength(p_, f_n); }
  [[nodiscard]] double residual_strength(double f_n) const { return residual_shear_strength(p_, f_n); }

  // Applies relative displacement increments (du_n compression positive) and returns the forces.
  ContactForces update(BondState& s, double du_n, double du_s) const noexcept {
    s.u_n += du_n;
    const double u_n = s.u_n;
    double f_n;
    if (s.status == BondStatus::intact) {
      f_n = u_n >= 0.0 ? p_.k_c * u_n : p_.k_t * u_n;
      if (f_n < -p_.R_tb) [[unlikely]] {
        s.status = BondStatus::broken_tension;
        f_n = 0.0;
      } else if (f_n > p_.R_cb) [[unlikely]] {
        s.status = BondStatus::crushed;
      }
    } else {
      f_n = u_n > 0.0 ? p_.k_c * u_n : 0.0;
    }

    double f_s = s.f_s + p_.k_s * du_s;
    const double magnitude = std::fabs(f_s);
    const double friction = f_n > 0.0 ? p_.mu * f_n : 0.0;
    if (s.status == BondStatus::intact) {
      // R_s0 <= R_sb and μF_n <= R_sb, so below both the bond is certainly elastic.
      // (std::max, not std::fmax: both operands are finite, and fmax is a library call.)
      const double lower = std::max(f_n > -p_.R_tb ? p_.R_s0 : 0.0, friction);
      if (magnitude > lower) [[unlikely]] {
        if (!within_peak(f_n, magnitude)) {
          s.status = BondStatus::broken_shear;
          if (f_n <= 0.0) {  // the tension the bond carried is released with it
            f_n = 0.0;
            f_s = 0.0;
          } else {
            f_s = std::copysign(friction, f_s);
          }
        }
      }
    } else if (magnitude > friction) {
      f_s = std::copysign(friction, f_s);  // Coulomb slip; friction is 0 for an open contact
    }
    s.f_s = f_s;
    return {f_n, f_s};
  }

 private:
  // True if |F_s| = magnitude does not exceed R_sb(f_n); magnitude is above the cheap lower bound.
  [[nodiscard]] bool within_peak(double f_n, double magnitude) const noexcept {
    if (f_n <= 0.0) return false;  // lower bound was exactly R_s0 (or 0 below -R_tb)
    // Bernoulli: (1+x)^n <= 1 + n·x for x >= 0, 0 <= n <= 1 — an upper bound without pow().
    const double x = f_n * m_over_R_tb_;
    if (magnitude > p_.R_s0 * (1.0 + p_.n * x) && magnitude > p_.mu * f_n) return false;
    return magnitude <= peak_shear_strength(p_, f_n);
  }

  BondParameters p_{};
  double m_over_R_tb_ = 0.0;
};

}  // namespace bondlab::contactlaw
