#pragma once
// The base law extended by effects: the one state machine of law.hpp with a runtime list of
// effects at its hooks. Same interface as BondLaw (State, initial_state(), parameters(), update()),
// so virtual rod tests, simulate_curve, the fitter and the DEM engine run it unchanged. With no
// effects, or with every effect parameter at its zero value, it reproduces BondLaw bit for bit.
//
// Its state (ExtendedState) carries what the law keeps for the hooks (the slip path since a shear
// break, where the bond broke or was crushed, the strength it broke at, the rolling spring) and
// each effect's own history: the list gives every effect its offset in ExtendedState::history, in
// list order, from the sizes the effects declare, so that drivers, sample files and checkpoints
// store any effect's history without knowing it (history_names()).

#include <array>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/effect.hpp"

namespace bondlab::contactlaw {

struct ActiveEffect {
  const Effect* effect = nullptr;
  std::vector<double> values;  // in effect->parameters() order
};

// The hooks of law.hpp as calls along a list of effects, each applied to the previous one's result.
class EffectList {
 public:
  using State = ExtendedState;
  static constexpr bool kNone = false;

  EffectList() = default;
  // Validates the values against each effect's bounds and checks, and that the effects' history fits
  // a contact (kEffectHistoryCapacity); throws std::invalid_argument naming the effect.
  EffectList(
      std::vector<ActiveEffect> effects);  // NOLINT(google-explicit-constructor): a list is its effects
  EffectList(std::initializer_list<ActiveEffect> effects)  // NOLINT(google-explicit-constructor)
      : EffectList(std::vector<ActiveEffect>(effects)) {}

  [[nodiscard]] const std::vector<ActiveEffect>& list() const noexcept { return effects_; }
  [[nodiscard]] bool empty() const noexcept { return effects_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return effects_.size(); }
  [[nodiscard]] auto begin() const noexcept { return effects_.begin(); }
  [[nodiscard]] auto end() const noexcept { return effects_.end(); }

  // Whether an effect acts in the rolling direction; the history slots used, and their names
  // ("effect.variable", in slot order).
  [[nodiscard]] bool rolling() const noexcept { return rolling_; }
  [[nodiscard]] std::size_t history_size() const noexcept { return history_size_; }
  [[nodiscard]] std::vector<std::string> history_names() const;

  // ---- the force hooks, each along the effects that override it
  [[nodiscard]] double elastic_normal(double f, double u_n, const BondParameters& p, const State& s) const {
    for (const auto e : along(ForceHook::elastic_normal))
      f = effect(e)->elastic_normal({f, u_n, p}, own(e, s));
    return f;
  }
  [[nodiscard]] double elastic_shear(double f, double u_e, double f_n, double peak, const BondParameters& p,
                                     const State& s) const {
    for (const auto e : along(ForceHook::elastic_shear))
      f = effect(e)->elastic_shear({f, u_e, f_n, peak, p}, own(e, s));
    return f;
  }
  [[nodiscard]] double peak_shear(double r, double f_n, const BondParameters& p, const State& s) const {
    for (const auto e : along(ForceHook::peak_shear)) r = effect(e)->peak_shear({r, f_n, p}, own(e, s));
    return r;
  }
  [[nodiscard]] double residual_shear(double r, double f_n, double slip, const BondParameters& p,
                                      const State& s) const {
    for (const auto e : along(ForceHook::residual_shear))
      r = effect(e)->residual_shear({r, f_n, slip, p}, own(e, s));
    return r;
  }
  [[nodiscard]] double post_peak_shear(double limit, double peak, double residual, double slip, double f_n,
                                       const BondParameters& p, const State& s) const {
    for (const auto e : along(ForceHook::post_peak_shear))
      limit = effect(e)->post_peak_shear({limit, peak, residual, slip, f_n, p}, own(e, s));
    return limit;
  }
  [[nodiscard]] double post_crush_normal(double f, double closure, const BondParameters& p,
                                         const State& s) const {
    for (const auto e : along(ForceHook::post_crush_normal))
      f = effect(e)->post_crush_normal({f, closure, p}, own(e, s));
    return f;
  }
  [[nodiscard]] double post_break_tension(double t, double opening, const BondParameters& p,
                                          const State& s) const {
    for (const auto e : along(ForceHook::post_break_tension))
      t = effect(e)->post_break_tension({t, opening, p}, own(e, s));
    return t;
  }
  // Whether an intact bond's shear strength, or its elastic shear branch, depends on an effect: if
  // not, the base law's floor max(R_s0, μF_n) <= R_sb tells an elastic step without the power law.
  [[nodiscard]] bool shapes_shear_strength() const noexcept {
    return !along(ForceHook::peak_shear).empty() || !along(ForceHook::elastic_shear).empty();
  }

  // ---- the rolling direction: the largest stiffness and limit, the smallest peak moment
  [[nodiscard]] double rolling_stiffness(bool bonded, double f_n, double mean_radius, const BondParameters& p,
                                         const State& s) const;
  [[nodiscard]] double peak_moment(double f_n, double mean_radius, const BondParameters& p,
                                   const State& s) const;
  // A lower bound of peak_moment at f_n (the smallest of the effects' peak_moment_floor).
  [[nodiscard]] double peak_moment_floor(double f_n, double mean_radius, const BondParameters& p,
                                         const State& s) const;
  [[nodiscard]] double rolling_limit(double f_n, double mean_radius, const BondParameters& p,
                                     const State& s) const;
  // The largest k_r any contact can have (a fresh contact, bonded or not), for the time step.
  [[nodiscard]] double largest_rolling_stiffness(const BondParameters& p) const;

  // ---- history and per-bond properties
  [[nodiscard]] double strength_factor(const State& s) const {
    if (!scatters_) return 1.0;
    double factor = 1.0;
    for (std::size_t e = 0; e < effects_.size(); ++e) factor *= effect(e)->strength_factor(own(e, s));
    return factor;
  }
  // A fresh contact's history: every variable at its declared initial value.
  void initialise(State& s) const;
  // A bond forms at `contact`: the effects that draw a property per bond draw it.
  void bond_formed(State& s, std::uint64_t contact, const BondParameters& p) const;
  // After an update: the effects that keep a history write it.
  void after_increment(State& s, const Increment& increment) const {
    if (!writes_history_) return;
    for (std::size_t e = 0; e < effects_.size(); ++e) {
      if (sizes_[e] > 0) effect(e)->after_increment(increment, own_mutable(e, s));
    }
  }

 private:
  [[nodiscard]] const Effect* effect(std::size_t e) const { return effects_[e].effect; }
  [[nodiscard]] std::span<const std::uint8_t> along(ForceHook hook) const noexcept {
    return by_hook_[static_cast<std::size_t>(hook)];
  }
  [[nodiscard]] Own own(std::size_t e, const State& s) const {
    return {EffectValues(effects_[e].values),
            EffectHistory(std::span<const double>(s.history.data() + offsets_[e], sizes_[e]))};
  }
  [[nodiscard]] OwnMutable own_mutable(std::size_t e, State& s) const {
    return {EffectValues(effects_[e].values),
            MutableEffectHistory(std::span<double>(s.history.data() + offsets_[e], sizes_[e]))};
  }

  std::vector<ActiveEffect> effects_;
  std::vector<std::size_t> offsets_, sizes_;  // each effect's history slots
  // Per force hook, the effects (indices in list order) that override it.
  std::array<std::vector<std::uint8_t>, kForceHookCount> by_hook_;
  std::size_t history_size_ = 0;
  bool rolling_ = false, writes_history_ = false, scatters_ = false;
};

using ExtendedLaw = Law<EffectList>;

// Effects named in a law file's [effects] table, looked up in the registry. Parameters not given
// take their zero value. Throws InputError for unknown effects or parameters, values out of bounds.
[[nodiscard]] std::vector<ActiveEffect> effects_from(
    const std::map<std::string, std::map<std::string, double>>& table, const std::string& source);
[[nodiscard]] std::map<std::string, std::map<std::string, double>> effects_table(
    const std::vector<ActiveEffect>& effects);

// The one parser of an effect list as users type it on command lines: "NAME,NAME,..." (names of
// registered effects, in the order given; "" gives an empty list). Throws InputError naming `what`
// (e.g. "--effects") and the unknown name.
[[nodiscard]] std::vector<std::string> parse_effect_list(const std::string& text, const std::string& what);

}  // namespace bondlab::contactlaw
