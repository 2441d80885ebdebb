#pragma once
// The bond contact law (paper Section 3.1, Fig. 10): ONE state machine, templated on the effects
// that extend it. `Law<NoEffects>` (BondLaw, bond_law.hpp) is the paper's law; `Law<EffectList>`
// (ExtendedLaw, extended_law.hpp) calls a runtime list of effects at the hooks. Both instantiate
// the same update(); NoEffects' hooks are static identities that inline away, so the base law
// costs what a hand-written one would. With an empty effect list, or every effect at its zero
// value, the extended law gives the base law's results bit for bit (tests/contactlaw).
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
//   * The shear history is the elastic shear displacement u_s, the total spring: F_s = k_s·u_s
//     (times whatever the effects' elastic hook makes of it for an intact bond). Total, not
//     incremental, because an effect's non-linear elastic branch must be a function of u_s, not
//     of the path. When the contact slides, u_s is cut back so that k_s·u_s is the Coulomb limit
//     (as LAMMPS rescales its tangential history); the slid part is plastic slip.
//   * When the bond breaks in shear the elastic shear displacement is *not* kept: the spring is
//     reset to the residual force sign(F_s)·R_sbr, so unloading after a break starts from the
//     residual and reversal needs only 2R_sbr/k_s to slide the other way.
//   * A normal force that changes while sliding moves the Coulomb limit with it: if F_n drops,
//     F_s is cut back to μF_n in the same update; if F_n rises, the contact sticks and the next
//     shear increments load the spring elastically from the current force.
//   * The normal response is evaluated first, so a bond that breaks in tension or is crushed
//     within an increment is already broken when that increment's shear force is checked.
//   * A bond that breaks in shear while its normal force is tensile (-R_tb < F_n <= 0) can no
//     longer carry that tension: the update returns F_n = 0 and F_s = 0 (the grains separate).
//   * A contact without bond carries shear only under compression (F_n > 0); when it opens
//     (u_n <= 0) both forces are zero and the spring resets.
//   * Unloading and reloading below the strengths are elastic along the same line: no
//     dissipation, no damage. Crushing does not change k_c (the paper's Section 3.1 choice).
//
// The law is free of DEM bookkeeping: it reads displacement increments and returns forces. What a
// driver may ask besides update(): a fresh contact's state, whether an open contact can skip the
// update (rests_open), the elastic energy of a state, the stiffnesses for a stable time step.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <type_traits>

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

// Per-contact state of the base law: two displacements and the status (24 bytes).
struct BondState {
  double u_n = 0.0;  // normal displacement, compression positive [m] (overlap in the DEM)
  double u_s = 0.0;  // elastic shear displacement of the shear spring [m]; F_s = k_s·u_s
  BondStatus status = BondStatus::intact;

  friend bool operator==(const BondState&, const BondState&) = default;
};

// Per-contact state of a law extended by effects: what the law keeps for the hooks beyond
// BondState (the slip since a shear break, where the bond broke, the strength it broke at, the
// rolling spring) and the effects' own history, each effect's variables at the offset the effect
// list gave it (extended_law.hpp).
inline constexpr std::size_t kEffectHistoryCapacity = 8;  // doubles a contact holds for all effects
struct ExtendedState : BondState {
  double slip = 0.0;           // slip path length under load since the bond broke in shear [m]
  double u_n_at_event = 0.0;   // normal displacement at the tensile break or at crushing [m]
  double peak_at_break = 0.0;  // shear strength the bond broke at [N]
  double u_r = 0.0;            // elastic rotation of the rolling spring [rad]: M = k_r·u_r
  std::array<double, kEffectHistoryCapacity> history{};  // the effects' own variables

  friend bool operator==(const ExtendedState&, const ExtendedState&) = default;
};

// What a driver hands the law at one contact and one step: the relative displacement increments
// and, for the rolling direction, the relative rotation and the contact's size.
struct ContactKinematics {
  double du_n = 0.0;         // normal, compression positive [m]
  double du_s = 0.0;         // shear [m]
  double dtheta = 0.0;       // relative rotation θ_j − θ_i [rad]
  double mean_radius = 0.0;  // r̄ = (r_i + r_j)/2 [m]
};

// What the law returns.
struct ContactForces {
  double f_n = 0.0;     // normal force, compression positive [N]
  double f_s = 0.0;     // shear force [N], same sign convention as the shear displacement
  double moment = 0.0;  // rolling moment [N·m], resisting the relative rotation θ_j − θ_i
};

// The base law: no hooks; its State has no history beyond the two springs.
struct NoEffects {
  using State = BondState;
  static constexpr bool kNone = true;
  [[nodiscard]] static constexpr bool empty() noexcept { return true; }
};

// The base law's constants as its update() rounds them, for one contact (V = double) or broadcast
// to SIMD lanes (V = lanes::Lanes4): what a driver that runs the law's rules in lanes needs.
template <class V>
struct LaneConstants {
  V k_c, k_t, k_s, mu, inv_k_s;
  V minus_R_tb, R_cb;
  V peak_floor;  // a lower bound of R_sb for F_n > −R_tb (Law::peak_strength_floor)
  template <class W>
  [[nodiscard]] LaneConstants<W> as() const {
    return {W(k_c), W(k_t), W(k_s), W(mu), W(inv_k_s), W(minus_R_tb), W(R_cb), W(peak_floor)};
  }
};

// A contact after a base-law increment: its springs and forces.
template <class V>
struct LaneUpdate {
  V u_n, f_n, u_s, f_s;
};

// An intact bond after an increment on its elastic branches, and whether the increment may have
// left them (a tensile break, crushing, or |F_s| above the envelope's lower bound): where it may,
// the full update() decides, from the state before the increment.
template <class V>
struct IntactTrial {
  LaneUpdate<V> elastic;
  lanes::mask_t<V> may_fail;
};

template <class Effects>
class Law {
 public:
  using State = typename Effects::State;
  using EffectsType = Effects;
  static constexpr bool kBase = Effects::kNone;  // no hook can change anything

  Law() = default;
  // Validates the parameters (std::invalid_argument); the effects validate their own values.
  explicit Law(const BondParameters& parameters, Effects effects = {})
      : p_(parameters),
        effects_(std::move(effects)),
        inv_k_s_(parameters.k_s > 0.0 ? 1.0 / parameters.k_s : 0.0),
        r_s0_bound_(parameters.R_tb > 0.0 ? parameters.R_s0 : 0.0) {
    validate(p_);
  }

  [[nodiscard]] const BondParameters& parameters() const noexcept { return p_; }
  [[nodiscard]] const Effects& effects() const noexcept { return effects_; }

  // A fresh contact with normal displacement u_n: bonded if the law has a bond (R_tb > 0).
  // `contact` identifies the contact for effects that draw a property per bond (strength scatter:
  // the DEM passes the pair, the rod driver the specimen), so that a draw does not depend on the
  // order in which bonds form.
  [[nodiscard]] State bonded_state(double u_n = 0.0, std::uint64_t contact = 0) const {
    State s = unbonded_state(u_n);
    if (p_.R_tb > 0.0) {
      s.status = BondStatus::intact;
      if constexpr (!kBase) effects_.bond_formed(s, contact, p_);
    }
    return s;
  }
  [[nodiscard]] State unbonded_state(double u_n = 0.0) const noexcept {
    State s{};
    s.u_n = u_n;
    s.status = BondStatus::unbonded;
    if constexpr (!kBase) effects_.initialise(s);
    return s;
  }
  [[nodiscard]] State initial_state(std::uint64_t contact = 0) const { return bonded_state(0.0, contact); }

  // R_sb of an intact bond and R_sbr of a contact without bond, after the effects' strength hooks
  // (at a fresh contact's history, or at the given state's).
  [[nodiscard]] double peak_strength(double f_n) const { return peak_strength(f_n, unbonded_state()); }
  [[nodiscard]] double peak_strength(double f_n, const State& s) const {
    const double factor = strength_factor(s);
    return factor == 1.0 ? peak_for(f_n, s, p_) : peak_for(f_n, s, scaled(factor));
  }
  [[nodiscard]] double residual_strength(double f_n, double slip = 0.0) const {
    return residual_strength(f_n, slip, unbonded_state());
  }
  [[nodiscard]] double residual_strength(double f_n, double slip, const State& s) const {
    if constexpr (kBase) {
      (void)slip, (void)s;
      return std::max(residual_shear_strength(p_, f_n), 0.0);
    } else {
      return std::max(effects_.residual_shear(residual_shear_strength(p_, f_n), f_n, slip, p_, s), 0.0);
    }
  }

  // Stiffnesses of the linear branches, for a stable time step (effects that stiffen a branch
  // beyond them must be covered by the driver's safety factor).
  [[nodiscard]] double normal_stiffness() const noexcept { return std::max(p_.k_t, p_.k_c); }
  [[nodiscard]] double shear_stiffness() const noexcept { return p_.k_s; }
  // The rolling spring's largest stiffness k_r [N·m/rad] (0: the law has no rolling resistance).
  [[nodiscard]] double rolling_stiffness() const {
    if constexpr (kBase) {
      return 0.0;
    } else {
      return effects_.largest_rolling_stiffness(p_);
    }
  }
  // Whether the law acts in the rolling direction (a driver without rotation refuses it).
  [[nodiscard]] bool uses_rotation() const noexcept {
    if constexpr (kBase) {
      return false;
    } else {
      return effects_.rolling();
    }
  }
  // 1/k_s as update() multiplies by it (0 for k_s = 0), for a driver that repeats the base law's
  // arithmetic in SIMD lanes and must round alike.
  [[nodiscard]] double inverse_shear_stiffness() const noexcept { return inv_k_s_; }
  // A lower bound of the base law's R_sb for F_n > −R_tb (R_s0 when the law has a bond, else 0):
  // below max(it, μF_n) an intact bond is certainly elastic, and update() skips the power law.
  [[nodiscard]] double peak_strength_floor() const noexcept { return r_s0_bound_; }

  // The constants of the base law's rules (without_bond, intact_trial), as update() uses them.
  // (A member template, so that an explicit instantiation of the extended law does not define it:
  // clang 14 ignores the constraint there.)
  template <bool Base = kBase>
  [[nodiscard]] LaneConstants<double> lane_constants() const noexcept requires Base {
    return {p_.k_c, p_.k_t, p_.k_s, p_.mu, inv_k_s_, -p_.R_tb, p_.R_cb, r_s0_bound_};
  }

  // The base law's branch rules, written once for one contact (V = double) and for SIMD lanes
  // (V = lanes::Lanes4; the DEM's AVX2 kernel runs them four contacts at a time): selects, not
  // branches, in the order update() applies them.
  //
  // A contact whose bond is gone or never was, from springs (u_n0, u_s0) by (du_n, du_s): linear
  // k_c in compression, no tension, Coulomb sliding at R_sbr; where `open` (the driver found the
  // discs apart), what rests_open() leaves (springs at rest, no force).
  template <class V>
  [[nodiscard, gnu::always_inline]] static LaneUpdate<V> without_bond(const LaneConstants<V>& c,
                                                                      const lanes::mask_t<V>& open,
                                                                      const V& u_n0, const V& du_n,
                                                                      const V& u_s0, const V& du_s) {
    using lanes::select;
    const V zero(0.0);
    const V u_n = u_n0 + du_n;
    const V f_n = select(u_n > zero, c.k_c * u_n, zero);
    const V limit = lanes::larger(coulomb_residual(c.mu, f_n), zero);
    const V u_trial = u_s0 + du_s;
    const V f_trial = c.k_s * u_trial;
    const auto slides = lanes::magnitude(f_trial) > limit;
    const V f_s = select(slides, lanes::with_sign_of(limit, f_trial), f_trial);
    const V u_s = select(slides, f_s * c.inv_k_s, u_trial);
    return {select(open, zero, u_n), select(open, zero, f_n), select(open, zero, u_s),
            select(open, zero, f_s)};
  }
  // An intact bond from springs (u_n0, u_s0) by (du_n, du_s) on its elastic branches (k_t in
  // tension, k_c in compression, k_s in shear), and whether it may fail there: below
  // max(R_s0, μF_n) <= R_sb it certainly does not (exactly so in floating point: pow(1 + mF_n/R_tb,
  // n) >= 1), so the power law is left to update() for the few that come near the envelope.
  template <class V>
  [[nodiscard, gnu::always_inline]] static IntactTrial<V> intact_trial(const LaneConstants<V>& c,
                                                                       const V& u_n0, const V& du_n,
                                                                       const V& u_s0, const V& du_s) {
    using lanes::select;
    const V zero(0.0);
    const V u_n = u_n0 + du_n;
    const V f_n = select(u_n >= zero, c.k_c * u_n, c.k_t * u_n);
    const V friction = coulomb_residual(c.mu, f_n);
    const V floor = select(f_n > c.minus_R_tb, c.peak_floor, zero);
    const V lower = lanes::larger(floor, friction);
    const V u_s = u_s0 + du_s;
    const V f_s = c.k_s * u_s;
    const lanes::mask_t<V> may_fail = (f_n < c.minus_R_tb) | (f_n > c.R_cb) | (lanes::magnitude(f_s) > lower);
    return {{u_n, f_n, u_s, f_s}, may_fail};
  }

  // Energy stored in the linear springs of a state: ½k u_n² + ½k_s u_s² (+ ½k_r u_r²) [J].
  [[nodiscard]] double elastic_energy(const State& s) const {
    const bool loaded = s.u_n > 0.0 || s.status == BondStatus::intact;
    const double k_n = s.u_n >= 0.0 ? p_.k_c : p_.k_t;
    const double springs = (loaded ? 0.5 * k_n * s.u_n * s.u_n : 0.0) + 0.5 * p_.k_s * s.u_s * s.u_s;
    if constexpr (kBase) {
      return springs;
    } else {
      if (s.u_r == 0.0) return springs;
      const double k_r = effects_.rolling_stiffness(s.status == BondStatus::intact, 0.0, 0.0, p_, s);
      return springs + 0.5 * k_r * s.u_r * s.u_r;
    }
  }

  // The contact is open (normal displacement u_n <= 0, the discs apart). True when the law carries
  // no force there whatever the increments: the driver may skip update() and the state is put in
  // its rest form (no displacement left in any spring; status and bond history kept), which is
  // what update() would leave behind. False while a bond, or an effect's cohesive zone, acts
  // across the gap.
  bool rests_open(State& s, double u_n) const noexcept {
    if (s.status == BondStatus::intact) return false;
    if constexpr (!kBase) {
      if (s.status == BondStatus::broken_tension &&
          effects_.post_break_tension(0.0, std::max(s.u_n_at_event - u_n, 0.0), p_, s) > 0.0) {
        return false;
      }
      if (s.u_r != 0.0) s.u_r = 0.0;
    }
    if (s.u_n != 0.0 || s.u_s != 0.0) {  // written only when it changes: the DEM streams these
      s.u_n = 0.0;
      s.u_s = 0.0;
    }
    return true;
  }

  // The base law's update of a contact whose bond is gone or never was (status not intact): update()
  // itself for such a contact and, when `open` (the driver found the discs apart), what
  // rests_open() leaves (springs at rest, no force). The rule is without_bond, which the DEM's SIMD
  // kernel runs in lanes. (Base law only: an effect may act on a contact without bond, which
  // update() handles.)
  template <bool Base = kBase>
  ContactForces update_without_bond(State& s, double du_n, double du_s,
                                    bool open) const noexcept requires Base {
    const auto u = without_bond(lane_constants(), open, s.u_n, du_n, s.u_s, du_s);
    s.u_n = u.u_n;
    s.u_s = u.u_s;
    return {u.f_n, u.f_s};
  }

  // Applies relative displacement increments (du_n compression positive) and returns the forces.
  ContactForces update(State& s, double du_n, double du_s) const noexcept(kBase) {
    return update(s, ContactKinematics{du_n, du_s, 0.0, 0.0});
  }
  ContactForces update(State& s, const ContactKinematics& k) const noexcept(kBase) {
    if constexpr (kBase) {
      if (s.status != BondStatus::intact) return update_without_bond(s, k.du_n, k.du_s, false);
      // An intact bond on its elastic branches (the common case): the rule the SIMD kernel runs.
      const auto trial = intact_trial(lane_constants(), s.u_n, k.du_n, s.u_s, k.du_s);
      if (!trial.may_fail) [[likely]] {
        s.u_n = trial.elastic.u_n;
        s.u_s = trial.elastic.u_s;
        return {trial.elastic.f_n, trial.elastic.f_s};
      }
    }
    const bool was_intact = s.status == BondStatus::intact;
    // The bond's own strengths: the law's, or scaled by the effects' factor (strength scatter).
    const double factor = strength_factor(s);
    BondParameters scaled_strengths;
    if (factor != 1.0) scaled_strengths = scaled(factor);
    const BondParameters& bp = factor != 1.0 ? scaled_strengths : p_;
    s.u_n += k.du_n;
    double f_n = normal_force(s, k.du_n, bp);
    ContactForces out;
    if (s.status == BondStatus::intact) {
      out = intact_shear_and_moment(s, k, f_n, bp, factor);
    } else {
      out = loose_shear_and_moment(s, k, f_n);
    }
    if constexpr (!kBase) {
      effects_.after_increment(
          s, {k.du_n, k.du_s, k.dtheta, out.f_n, out.f_s, out.moment, s.status == BondStatus::intact,
              was_intact && s.status != BondStatus::intact, p_});
    }
    return out;
  }

 private:
  // The effects' factor on every strength of this bond (1: the base law, or no scatter).
  [[nodiscard]] double strength_factor(const State& s) const {
    if constexpr (kBase) {
      (void)s;
      return 1.0;
    } else {
      return effects_.strength_factor(s);
    }
  }
  // The parameters with the bond's strengths scaled by `factor`.
  [[nodiscard]] BondParameters scaled(double factor) const {
    BondParameters p = p_;
    p.R_tb *= factor;
    p.R_s0 *= factor;
    p.R_cb *= factor;
    return p;
  }

  // R_sb at f_n with the bond's strengths `bp`, after the effects' hooks.
  [[nodiscard]] double peak_for(double f_n, const State& s, const BondParameters& bp) const {
    if constexpr (kBase) {
      (void)s;
      return std::max(peak_shear_strength(bp, f_n), 0.0);
    } else {
      return std::max(effects_.peak_shear(peak_shear_strength(bp, f_n), f_n, bp, s), 0.0);
    }
  }

  // The normal force after the increment (s.u_n already moved); marks a tensile break or crushing.
  // `bp`: the bond's strengths.
  double normal_force(State& s, double du_n, const BondParameters& bp) const {
    const double u_n = s.u_n;
    if (s.status == BondStatus::intact) {
      double f_n = intact_normal(u_n, s);
      if (f_n < -bp.R_tb) [[unlikely]] {
        s.status = BondStatus::broken_tension;
        double opening = 0.0;
        if constexpr (!kBase) {
          s.u_n_at_event = crossing(u_n - du_n, u_n, f_n, -bp.R_tb, s);
          opening = std::max(s.u_n_at_event - u_n, 0.0);
          return 0.0 - std::max(effects_.post_break_tension(0.0, opening, bp, s), 0.0);  // 0 - x: +0, not -0
        }
        return 0.0 - opening;
      }
      if (f_n > bp.R_cb) [[unlikely]] {
        s.status = BondStatus::crushed;
        if constexpr (!kBase) {
          s.u_n_at_event = crossing(u_n - du_n, u_n, f_n, bp.R_cb, s);
          f_n = std::max(effects_.post_crush_normal(f_n, u_n - s.u_n_at_event, bp, s), 0.0);
        }
      }
      return f_n;
    }
    if (u_n > 0.0) {
      double f_n = p_.k_c * u_n;
      if constexpr (!kBase) {
        if (s.status == BondStatus::crushed) {
          f_n = std::max(effects_.post_crush_normal(f_n, u_n - s.u_n_at_event, bp, s), 0.0);
        }
      }
      return f_n;
    }
    if constexpr (!kBase) {
      if (s.status == BondStatus::broken_tension) {
        const double opening = std::max(s.u_n_at_event - u_n, 0.0);
        return 0.0 - std::max(effects_.post_break_tension(0.0, opening, bp, s), 0.0);
      }
    }
    return 0.0;
  }

  // An intact bond's shear force and moment: elastic until (F_s/R_sb)² + (M/M_b)² exceeds 1 (the
  // shear strength alone without a rolling effect), then the residual in both directions.
  ContactForces intact_shear_and_moment(State& s, const ContactKinematics& k, double f_n,
                                        const BondParameters& bp, double factor) const {
    const double u_e = s.u_s + k.du_s;
    s.u_s = u_e;
    double f_s = p_.k_s * u_e;
    if constexpr (!kBase) {
      // With the strength and the elastic branch the base law's, the base law's floor holds: below
      // max(R_s0, μF_n) <= R_sb the bond is certainly elastic, and the power law is not needed.
      // With a moment, the same on the ellipse with the effects' floor of M_b: each share computed
      // against a smaller strength is at least as large in floating point (division and squaring
      // are monotone), so a sum within 1 there is within 1 with the true strengths.
      if (!effects_.shapes_shear_strength()) {
        const double strength_floor = certain_shear_strength(f_n, bp);
        if (!effects_.rolling()) {
          if (std::fabs(f_s) <= strength_floor) [[likely]]
            return {f_n, f_s, 0.0};
        } else {
          const double u_r = s.u_r + k.dtheta;
          const double moment = effects_.rolling_stiffness(true, f_n, k.mean_radius, p_, s) * u_r;
          const double m_floor = effects_.peak_moment_floor(f_n, k.mean_radius, p_, s) * factor;
          if (share_squared(f_s, strength_floor) + share_squared(moment, m_floor) <= 1.0) [[likely]] {
            s.u_r = u_r;
            return {f_n, f_s, moment};
          }
        }
      }
    }
    // The elastic hook may need the strength (a branch that bends over towards it).
    const double peak = peak_for(f_n, s, bp);
    double moment = 0.0;
    bool breaks;
    if constexpr (kBase) {
      breaks = std::fabs(f_s) > peak;
    } else {
      f_s = effects_.elastic_shear(f_s, u_e, f_n, peak, bp, s);
      if (effects_.rolling()) {
        s.u_r += k.dtheta;
        moment = effects_.rolling_stiffness(true, f_n, k.mean_radius, p_, s) * s.u_r;
        const double m_b = effects_.peak_moment(f_n, k.mean_radius, p_, s) * factor;
        breaks = share_squared(f_s, peak) + share_squared(moment, m_b) > 1.0;
      } else {
        breaks = std::fabs(f_s) > peak;
      }
    }
    if (!breaks) [[likely]]
      return {f_n, f_s, moment};
    s.status = BondStatus::broken_shear;
    double slip = 0.0;
    if constexpr (!kBase) {
      s.peak_at_break = peak;
      // The part of this increment beyond the peak is already slip (linear estimate), so that
      // a softening branch does not lag by one increment.
      slip = std::max(std::fabs(f_s) - peak, 0.0) * inv_k_s_;
      s.slip = slip;
    }
    const double residual = residual_strength(f_n, slip, s);
    double limit = residual;
    if constexpr (!kBase)
      limit = std::max(effects_.post_peak_shear(residual, peak, residual, slip, f_n, bp, s), 0.0);
    if (f_n <= 0.0 && limit <= 0.0) {  // the tension the bond carried is released with it
      f_n = 0.0;
      f_s = 0.0;
    } else {
      // At most the residual (a failure the shear force drove is always above it; one the moment
      // drove may leave a smaller shear force, which stays).
      f_s = std::fabs(f_s) > limit ? std::copysign(limit, f_s) : f_s;
    }
    s.u_s = f_s * inv_k_s_;
    if constexpr (!kBase) {
      if (effects_.rolling()) moment = rolling_residual(s, f_n, k.mean_radius, moment);
    }
    return {f_n, f_s, moment};
  }

  // The shear force and moment of a contact without bond: Coulomb sliding at the residual, the
  // rolling spring capped at the rolling limit; neither without compression.
  ContactForces loose_shear_and_moment(State& s, const ContactKinematics& k, double f_n) const {
    double slip = 0.0;
    if constexpr (!kBase) {
      if (s.status == BondStatus::broken_shear && f_n > 0.0)
        s.slip += std::fabs(k.du_s);  // slides under load
      slip = s.slip;
    }
    double limit = residual_strength(f_n, slip, s);
    if constexpr (!kBase) {
      if (s.status == BondStatus::broken_shear) {
        limit = std::max(effects_.post_peak_shear(limit, s.peak_at_break, limit, slip, f_n, p_, s), 0.0);
      }
      // Without compression there is no shear (the base law's residual is 0 there already).
      if (f_n <= 0.0) limit = 0.0;
    }
    const double u_trial = s.u_s + k.du_s;
    double f_s = p_.k_s * u_trial;
    if (std::fabs(f_s) > limit) {
      f_s = std::copysign(limit, f_s);  // Coulomb slip; the limit is 0 for an open contact
      s.u_s = f_s * inv_k_s_;
    } else {
      s.u_s = u_trial;
    }
    double moment = 0.0;
    if constexpr (!kBase) {
      if (effects_.rolling()) {
        s.u_r += k.dtheta;
        moment = rolling_residual(s, f_n, k.mean_radius,
                                  effects_.rolling_stiffness(false, f_n, k.mean_radius, p_, s) * s.u_r);
      }
    }
    return {f_n, f_s, moment};
  }

  // The moment of a contact without bond, from the elastic trial `moment`: capped at the rolling
  // limit (none without compression), the spring cut back to it.
  // Only the extended law has a rolling spring; the body is discarded for the base law (an
  // `if constexpr` rather than a requires-clause, which clang 14 ignores on explicit instantiation).
  double rolling_residual(State& s, double f_n, double mean_radius, double moment) const {
    if constexpr (kBase) {
      (void)s, (void)f_n, (void)mean_radius;
      return moment;
    } else {
      const double limit = f_n > 0.0 ? std::max(effects_.rolling_limit(f_n, mean_radius, p_, s), 0.0) : 0.0;
      if (std::fabs(moment) <= limit) return moment;
      const double capped = std::copysign(limit, moment);
      const double k_r = effects_.rolling_stiffness(false, f_n, mean_radius, p_, s);
      s.u_r = k_r > 0.0 ? capped / k_r : 0.0;
      return capped;
    }
  }

  // A lower bound of R_sb at f_n for the bond's strengths `bp` (intact_trial's, for one contact):
  // R_s0 above −R_tb when the law has a bond, μF_n in compression.
  [[nodiscard]] double certain_shear_strength(double f_n, const BondParameters& bp) const {
    const double floor = r_s0_bound_ > 0.0 && f_n > -bp.R_tb ? bp.R_s0 : 0.0;
    return std::max(floor, coulomb_residual(p_.mu, f_n));
  }

  // (a/b)², 0 where a is 0 (so that a zero moment against a zero peak moment adds nothing).
  static double share_squared(double a, double b) {
    if (a == 0.0) return 0.0;
    const double r = a / b;
    return r * r;
  }

  // Normal force of an intact bond at normal displacement u_n.
  [[nodiscard]] double intact_normal(double u_n, const State& s) const {
    const double linear = u_n >= 0.0 ? p_.k_c * u_n : p_.k_t * u_n;
    if constexpr (kBase) {
      (void)s;
      return linear;
    } else {
      return effects_.elastic_normal(linear, u_n, p_, s);
    }
  }
  // Where in the increment from u_before to u_after (force f_after) the intact branch met the
  // strength: linear between the ends. A history that starts at the failure (the opening after a
  // tensile break, the closure after crushing) then does not depend on where the increment that
  // crossed the strength happened to end, as the slip after a shear break does not either.
  [[nodiscard]] double crossing(double u_before, double u_after, double f_after, double strength,
                                const State& s) const {
    const double f_before = intact_normal(u_before, s);
    if (!(f_after != f_before)) return u_after;
    const double t = std::clamp((strength - f_before) / (f_after - f_before), 0.0, 1.0);
    return u_before + t * (u_after - u_before);
  }

  BondParameters p_{};
  Effects effects_{};
  double inv_k_s_ = 0.0;
  double r_s0_bound_ = 0.0;  // R_s0 when the law has a bond: a lower bound of R_sb for F_n > -R_tb
};

}  // namespace bondlab::contactlaw
