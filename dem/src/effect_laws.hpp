#pragma once
// The extended law with a list of the effects strength_scatter, rolling_friction and bond_rolling
// (each at most once, in any order), statically typed: what the step runs instead of the effect
// list's virtual hooks when the law's effects are only these (EngineSettings::effect_fast_paths).
// Every other list runs the general path (the extended law itself). The three act on separate
// hooks (the bond's strength factor; the rolling spring and limit of a contact without bond; an
// intact bond's rolling spring and peak moment), which the effect list combines by product, max and
// min, so that any order of them is the same law.
//
// The laws are the base law's rules (Law::without_bond, Law::intact_trial, the same rules the AVX2
// kernel runs) plus what the effects add, and hand an increment that may leave an intact bond's
// elastic branches to the extended law's own update(), so a contact gets the extended law's bits:
//   * strength_scatter: the bond's strengths (R_tb, R_s0, R_cb) are the law's times the factor the
//     bond drew when it formed (its history slot); the trial's bounds are scaled by it as
//     update() scales the strengths (x·factor, the same products);
//   * rolling_friction: a contact without bond carries M = k_r·u_r up to μ_r F_n r̄ (none without
//     compression), the spring cut back to the cap; an intact bond's rolling spring has no
//     stiffness of its own (M = 0·u_r, which keeps the sign of zero update() gives);
//   * bond_rolling: an intact bond carries M = k_r·u_r; the increment stays here only where the
//     ellipse (F_s/R_sb)² + (M/M_b)² <= 1 holds with the floors max(R_s0, μF_n) <= R_sb and
//     M_b0 <= M_b (Law::intact_shear_and_moment's test, so the power laws are not evaluated), and
//     goes to update() otherwise. The bond's failure criterion without it, (F_s/R_sb)² + 0 > 1, is
//     left to update() wherever the trial's bound |F_s| <= max(R_s0, μF_n) <= R_sb does not hold.
// They keep the extended state's bookkeeping that the effects do not read but files store: the
// slip under load of a bond broken in shear (update() adds |du_s| while F_n > 0).
// The AVX2 lanes run strength_scatter alone and rolling_friction alone; the other lists run the
// scalar walk with the law inlined.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

#include "bondlab/contactlaw/extended_law.hpp"
#include "engine_internal.hpp"

namespace bondlab::dem::engine_detail {

// The effects a fast law holds, as bits (0: none, the general path).
inline constexpr unsigned kScatterBit = 1, kRollingFrictionBit = 2, kBondRollingBit = 4;

// Which fast law an extended law's effect list is: 0 unless every effect is one of the three, each
// at most once.
inline unsigned fast_effects_of(const cl::ExtendedLaw& law) {
  unsigned bits = 0;
  for (const auto& active : law.effects()) {
    const std::string_view name = active.effect->name();
    const unsigned bit = name == "strength_scatter"   ? kScatterBit
                         : name == "rolling_friction" ? kRollingFrictionBit
                         : name == "bond_rolling"     ? kBondRollingBit
                                                      : 0u;
    if (bit == 0 || (bits & bit) != 0) return 0;
    bits |= bit;
  }
  return bits;
}

// The value of parameter `name` of the list's effect `effect` (0 when the list has none).
inline double effect_value(const cl::ExtendedLaw& law, std::string_view effect, std::string_view name) {
  for (const auto& active : law.effects()) {
    if (active.effect->name() != effect) continue;
    const auto& parameters = active.effect->parameters();
    for (std::size_t i = 0; i < parameters.size(); ++i)
      if (parameters[i].name == name) return active.values[i];
  }
  return 0.0;
}

// The first history slot of the list's effect `effect` (its variables follow the earlier effects').
inline std::size_t history_slot(const cl::ExtendedLaw& law, std::string_view effect) {
  std::size_t slot = 0;
  for (const auto& active : law.effects()) {
    if (active.effect->name() == effect) return slot;
    slot += active.effect->history_variables().size();
  }
  return slot;
}

template <unsigned kBits>
class EffectLaw {
 public:
  using State = cl::ExtendedState;
  static constexpr bool kBase = false;
  static constexpr bool kScatter = (kBits & kScatterBit) != 0;
  static constexpr bool kFriction = (kBits & kRollingFrictionBit) != 0;
  static constexpr bool kBondRolling = (kBits & kBondRollingBit) != 0;
  static constexpr bool kRolling = kFriction || kBondRolling;  // contacts carry moments
  // What the AVX2 lanes run (contact_kernel_avx2.hpp): one of the two effects alone.
  static constexpr bool kLanes = kBits == kScatterBit || kBits == kRollingFrictionBit;
  // No effect acts across a gap: an open contact without bond rests whatever its opening.
  static constexpr bool kOpening = false;

  explicit EffectLaw(const cl::ExtendedLaw& law) : full_(&law) {
    const auto& p = law.parameters();
    base_ = {
        p.k_c, p.k_t, p.k_s, p.mu, law.inverse_shear_stiffness(), -p.R_tb, p.R_cb, law.peak_strength_floor()};
    if constexpr (kScatter) factor_slot_ = history_slot(law, "strength_scatter");
    // As the effect list takes them: the largest of 0 and the effects' stiffnesses.
    if constexpr (kFriction) {
      k_r_ = std::max(0.0, effect_value(law, "rolling_friction", "k_r"));
      mu_r_ = effect_value(law, "rolling_friction", "mu_r");
    }
    if constexpr (kBondRolling) {
      k_rb_ = std::max(0.0, effect_value(law, "bond_rolling", "k_r"));
      // bond_rolling's peak_moment_floor: M_b0 where the bond holds (unscaled R_tb, as the law
      // hands the rolling hooks its own parameters).
      m_b0_ = effect_value(law, "bond_rolling", "M_b0");
      minus_r_tb_ = p.R_tb > 0.0 ? -p.R_tb : std::numeric_limits<double>::infinity();
    }
  }

  // The base law's constants (the trial's bounds of an unscaled bond).
  [[nodiscard]] const cl::LaneConstants<double>& lane_constants() const noexcept { return base_; }
  // rolling_friction's spring and coefficient (the lanes' constants).
  [[nodiscard]] double rolling_stiffness() const noexcept { return k_r_; }
  [[nodiscard]] double rolling_friction() const noexcept { return mu_r_; }

  // The extended law's rests_open for these effects (none carries tension after a break).
  bool rests_open(State& s, double) const noexcept {
    if (s.status == cl::BondStatus::intact) return false;
    if (s.u_r != 0.0) s.u_r = 0.0;
    if (s.u_n != 0.0 || s.u_s != 0.0) {
      s.u_n = 0.0;
      s.u_s = 0.0;
    }
    return true;
  }

  [[gnu::always_inline]] cl::ContactForces update(State& s, const cl::ContactKinematics& k) const {
    if (s.status != cl::BondStatus::intact) {
      const auto u = cl::BondLaw::without_bond(base_, false, s.u_n, k.du_n, s.u_s, k.du_s);
      if (s.status == cl::BondStatus::broken_shear && u.f_n > 0.0) s.slip += std::fabs(k.du_s);
      s.u_n = u.u_n;
      s.u_s = u.u_s;
      double moment = 0.0;
      if constexpr (kRolling) moment = loose_moment(s, u.f_n, k.dtheta, k.mean_radius);
      return {u.f_n, u.f_s, moment};
    }
    const cl::LaneConstants<double> c = bond_constants(s);
    const auto trial = cl::BondLaw::intact_trial(c, s.u_n, k.du_n, s.u_s, k.du_s);
    if (trial.may_fail) [[unlikely]]
      return full_->update(s, k);
    double moment = 0.0;
    if constexpr (kBondRolling) {
      const double u_r = s.u_r + k.dtheta;
      moment = k_rb_ * u_r;
      const double f_n = trial.elastic.f_n;
      const double shear_floor =
          std::max(f_n > c.minus_R_tb ? c.peak_floor : 0.0, f_n > 0.0 ? c.mu * f_n : 0.0);
      const double moment_floor = (f_n > minus_r_tb_ ? m_b0_ : 0.0) * factor(s);
      if (share_squared(trial.elastic.f_s, shear_floor) + share_squared(moment, moment_floor) > 1.0)
          [[unlikely]]
        return full_->update(s, k);
      s.u_r = u_r;
    } else if constexpr (kFriction) {
      moment = bonded_moment(s, k.dtheta);
    }
    s.u_n = trial.elastic.u_n;
    s.u_s = trial.elastic.u_s;
    return {trial.elastic.f_n, trial.elastic.f_s, moment};
  }

  // The bond's strength factor (strength_scatter's only history variable; 1 without it).
  [[nodiscard]] double factor(const State& s) const noexcept {
    if constexpr (kScatter) {
      return s.history[factor_slot_];
    } else {
      (void)s;
      return 1.0;
    }
  }
  // An intact bond's rolling spring (no stiffness) after the rotation increment.
  [[gnu::always_inline]] static double bonded_moment(State& s, double dtheta) noexcept {
    s.u_r += dtheta;
    return 0.0 * s.u_r;
  }
  // (a/b)², 0 where a is 0: Law::share_squared.
  [[gnu::always_inline]] static double share_squared(double a, double b) noexcept {
    if (a == 0.0) return 0.0;
    const double r = a / b;
    return r * r;
  }
  // A contact without bond (touching): the rolling spring after the increment, capped at the
  // rolling limit as Law::rolling_residual caps it.
  [[gnu::always_inline]] double loose_moment(State& s, double f_n, double dtheta, double mean_radius) const {
    s.u_r += dtheta;
    const double moment = k_r_ * s.u_r;
    const double effect_limit = std::max(0.0, f_n > 0.0 ? mu_r_ * f_n * mean_radius : 0.0);
    const double limit = f_n > 0.0 ? std::max(effect_limit, 0.0) : 0.0;
    if (std::fabs(moment) <= limit) return moment;
    const double capped = std::copysign(limit, moment);
    s.u_r = k_r_ > 0.0 ? capped / k_r_ : 0.0;
    return capped;
  }

 private:
  // The trial's bounds of this bond: the base law's, its strengths scaled by the bond's factor.
  [[nodiscard]] cl::LaneConstants<double> bond_constants(const State& s) const noexcept {
    if constexpr (kScatter) {
      const double f = s.history[factor_slot_];
      cl::LaneConstants<double> c = base_;
      c.minus_R_tb = base_.minus_R_tb * f;
      c.R_cb = base_.R_cb * f;
      c.peak_floor = base_.peak_floor * f;
      return c;
    } else {
      (void)s;
      return base_;
    }
  }

  const cl::ExtendedLaw* full_;
  cl::LaneConstants<double> base_{};
  std::size_t factor_slot_ = 0;
  double k_r_ = 0.0, mu_r_ = 0.0;                      // rolling_friction
  double k_rb_ = 0.0, m_b0_ = 0.0, minus_r_tb_ = 0.0;  // bond_rolling
};

using ScatterLaw = EffectLaw<kScatterBit>;
using RollingFrictionLaw = EffectLaw<kRollingFrictionBit>;

// What the step asks of a law's type: the base law and the fast laws are small and held by value,
// run the AVX2 walk, and look at an open contact's opening only where an effect may act across it.
template <class Law>
struct LawTraits {
  static constexpr bool kFast = false;
  static constexpr bool kLanes = Law::kBase;
  static constexpr bool kOpening = !Law::kBase;
  static constexpr bool kRolling = !Law::kBase;
  static constexpr bool kScatter = false;
};
template <unsigned kBits>
struct LawTraits<EffectLaw<kBits>> {
  static constexpr bool kFast = true;
  static constexpr bool kLanes = EffectLaw<kBits>::kLanes;
  static constexpr bool kOpening = false;
  static constexpr bool kRolling = EffectLaw<kBits>::kRolling;
  static constexpr bool kScatter = EffectLaw<kBits>::kScatter;
};

}  // namespace bondlab::dem::engine_detail
