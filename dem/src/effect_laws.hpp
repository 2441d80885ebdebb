#pragma once
// The extended law with exactly one of two effects, statically typed: what the step runs instead
// of the effect list's virtual hooks when the law's effect list is [strength_scatter] alone or
// [rolling_friction] alone (EngineSettings::effect_fast_paths). Every other list runs the general
// path (the extended law itself).
//
// Both laws are the base law's rules (Law::without_bond, Law::intact_trial, the same rules the AVX2
// kernel runs) plus what the effect adds, and hand an increment that may leave an intact bond's
// elastic branches to the extended law's own update(), so a contact gets the extended law's bits:
//   * strength_scatter: the bond's strengths (R_tb, R_s0, R_cb) are the law's times the factor the
//     bond drew when it formed (its history slot); the trial's bounds are scaled by it as
//     update() scales the strengths (x·factor, the same products);
//   * rolling_friction: an intact bond's rolling spring has no stiffness (M = 0·u_r, which keeps
//     the sign of zero update() gives) and the bond's failure criterion (F_s/R_sb)² + 0 > 1 is
//     left to update() wherever the trial's bound |F_s| <= max(R_s0, μF_n) <= R_sb does not hold;
//     a contact without bond carries M = k_r·u_r up to μ_r F_n r̄ (none without compression), the
//     spring cut back to the cap.
// Both keep the extended state's bookkeeping that the effects do not read but files store: the
// slip under load of a bond broken in shear (update() adds |du_s| while F_n > 0).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "bondlab/contactlaw/extended_law.hpp"
#include "engine_internal.hpp"

namespace bondlab::dem::engine_detail {

enum class FastEffect : std::uint8_t { none, strength_scatter, rolling_friction };

// Which fast law an extended law's effect list is: none unless the list is exactly one of them.
inline FastEffect fast_effect_of(const cl::ExtendedLaw& law) {
  const auto& effects = law.effects();
  if (effects.size() != 1) return FastEffect::none;
  const std::string_view name = effects.list().front().effect->name();
  if (name == "strength_scatter") return FastEffect::strength_scatter;
  if (name == "rolling_friction") return FastEffect::rolling_friction;
  return FastEffect::none;
}

// The value of the effect's parameter `name` (the list's only effect).
inline double effect_value(const cl::ExtendedLaw& law, std::string_view name) {
  const auto& active = law.effects().list().front();
  const auto& parameters = active.effect->parameters();
  for (std::size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].name == name) return active.values[i];
  return 0.0;
}

template <FastEffect kEffect>
class EffectLaw {
 public:
  using State = cl::ExtendedState;
  static constexpr bool kBase = false;
  static constexpr bool kRolling = kEffect == FastEffect::rolling_friction;
  static constexpr bool kScatter = kEffect == FastEffect::strength_scatter;
  // Neither effect acts across a gap: an open contact without bond rests whatever its opening.
  static constexpr bool kOpening = false;

  explicit EffectLaw(const cl::ExtendedLaw& law) : full_(&law) {
    const auto& p = law.parameters();
    base_ = {
        p.k_c, p.k_t, p.k_s, p.mu, law.inverse_shear_stiffness(), -p.R_tb, p.R_cb, law.peak_strength_floor()};
    if constexpr (kRolling) {
      // As the effect list takes them: the largest of 0 and the effect's values.
      k_r_ = std::max(0.0, effect_value(law, "k_r"));
      mu_r_ = effect_value(law, "mu_r");
    }
  }

  // The base law's constants (the trial's bounds of an unscaled bond).
  [[nodiscard]] const cl::LaneConstants<double>& lane_constants() const noexcept { return base_; }
  [[nodiscard]] double rolling_stiffness() const noexcept { return k_r_; }
  [[nodiscard]] double rolling_friction() const noexcept { return mu_r_; }

  // The extended law's rests_open for these effects (neither carries tension after a break).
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
    const auto trial = cl::BondLaw::intact_trial(bond_constants(s), s.u_n, k.du_n, s.u_s, k.du_s);
    if (trial.may_fail) [[unlikely]]
      return full_->update(s, k);
    s.u_n = trial.elastic.u_n;
    s.u_s = trial.elastic.u_s;
    double moment = 0.0;
    if constexpr (kRolling) moment = bonded_moment(s, k.dtheta);
    return {trial.elastic.f_n, trial.elastic.f_s, moment};
  }

  // The bond's strength factor (strength_scatter's only history variable; 1 for rolling_friction).
  [[nodiscard]] static double factor(const State& s) noexcept {
    if constexpr (kScatter) {
      return s.history[0];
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
      const double f = s.history[0];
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
  double k_r_ = 0.0, mu_r_ = 0.0;
};

using ScatterLaw = EffectLaw<FastEffect::strength_scatter>;
using RollingFrictionLaw = EffectLaw<FastEffect::rolling_friction>;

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
template <FastEffect kEffect>
struct LawTraits<EffectLaw<kEffect>> {
  static constexpr bool kFast = true;
  static constexpr bool kLanes = true;
  static constexpr bool kOpening = false;
  static constexpr bool kRolling = EffectLaw<kEffect>::kRolling;
  static constexpr bool kScatter = EffectLaw<kEffect>::kScatter;
};

}  // namespace bondlab::dem::engine_detail
