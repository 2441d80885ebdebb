#pragma once
// The base law extended by effects: the one state machine of law.hpp with a runtime list of
// effects at its hooks. Same interface as BondLaw (State, initial_state(), parameters(), update()),
// so virtual rod tests, simulate_curve, the fitter and the DEM engine run it unchanged. With no
// effects, or with every effect parameter at its zero value, it reproduces BondLaw bit for bit.
//
// Its state (ExtendedState) carries what the hooks need beyond BondState: the slip path length
// since a shear break, the normal displacement at which the bond broke or was crushed and the
// strength it broke at.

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
  // Validates the values against each effect's bounds; throws std::invalid_argument.
  EffectList(
      std::vector<ActiveEffect> effects);  // NOLINT(google-explicit-constructor): a list is its effects
  EffectList(std::initializer_list<ActiveEffect> effects)  // NOLINT(google-explicit-constructor)
      : EffectList(std::vector<ActiveEffect>(effects)) {}

  [[nodiscard]] const std::vector<ActiveEffect>& list() const noexcept { return effects_; }
  [[nodiscard]] bool empty() const noexcept { return effects_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return effects_.size(); }
  [[nodiscard]] auto begin() const noexcept { return effects_.begin(); }
  [[nodiscard]] auto end() const noexcept { return effects_.end(); }

  [[nodiscard]] double elastic_normal(double f, double u_n, const BondParameters& p) const {
    for (const auto& e : effects_) f = e.effect->elastic_normal(f, u_n, p, e.values);
    return f;
  }
  [[nodiscard]] double elastic_shear(double f, double u_e, double f_n, double peak,
                                     const BondParameters& p) const {
    for (const auto& e : effects_) f = e.effect->elastic_shear(f, u_e, f_n, peak, p, e.values);
    return f;
  }
  [[nodiscard]] double peak_shear(double r, double f_n, const BondParameters& p) const {
    for (const auto& e : effects_) r = e.effect->peak_shear(r, f_n, p, e.values);
    return r;
  }
  [[nodiscard]] double residual_shear(double r, double f_n, double slip, const BondParameters& p) const {
    for (const auto& e : effects_) r = e.effect->residual_shear(r, f_n, slip, p, e.values);
    return r;
  }
  [[nodiscard]] double post_peak_shear(double limit, double peak, double residual, double slip, double f_n,
                                       const BondParameters& p) const {
    for (const auto& e : effects_)
      limit = e.effect->post_peak_shear(limit, peak, residual, slip, f_n, p, e.values);
    return limit;
  }
  [[nodiscard]] double post_crush_normal(double f, double closure, const BondParameters& p) const {
    for (const auto& e : effects_) f = e.effect->post_crush_normal(f, closure, p, e.values);
    return f;
  }
  [[nodiscard]] double post_break_tension(double t, double opening, const BondParameters& p) const {
    for (const auto& e : effects_) t = e.effect->post_break_tension(t, opening, p, e.values);
    return t;
  }

 private:
  std::vector<ActiveEffect> effects_;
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
