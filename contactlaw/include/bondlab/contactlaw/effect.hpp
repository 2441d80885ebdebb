#pragma once
// Effects: small, named extensions of the base bond law. An effect is one class that says
//   * what it is: a name, one sentence of physics, its parameters (name, unit, bounds, the zero
//     value that gives back the base law exactly, a typical value to start a fit from), the
//     per-contact history it keeps (names, units, initial values: LAMMPS granular sub-models'
//     size_history), the branches of the rod-test curves it acts on, and whether it acts in the
//     rolling direction (a moment);
//   * how it changes the law: it overrides one or more hooks below. Each hook receives a named
//     context (the quantity the base law and the effects before it computed, and what it depends
//     on) and the effect's own values and history at this contact, and returns the modified
//     quantity. The hooks are the places where the paper's simple law makes a choice — the elastic
//     branches, the strengths, what happens after a break or after crushing, the rolling spring —
//     so an effect changes the physics at one place and leaves the state machine (intact, broken,
//     crushed) to the law.
//
// The declarations are made once, in the effect's constructor, and hand back slots through which
// the hooks read their values and history by name:
//
//   class MyEffect final : public Effect {
//    public:
//     MyEffect() : Effect("my_effect", "one sentence of physics") {
//       rate_ = parameter({"rate", "1/m", 0.0, 1e4, 0.0, 100.0, "what it means"});
//       path_ = history({"path", "m", 0.0, "slip path under load so far"});
//       acts_on(TestType::shear, CurveBranch::pre_peak);
//     }
//     double peak_shear(const PeakShear& at, const Own& own) const override {
//       return at.strength * std::exp(-own.values[rate_] * own.history[path_]);
//     }
//     ...
//    private:
//     ParameterSlot rate_;
//     HistorySlot path_;
//   };
//
// Effects are registered once (effect_registry.hpp) and seen by `diagnose`, `calibrate --effects`,
// `rodtest --effect` and the DEM. The base BondLaw stays the fast, effect-free law of the DEM.

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "bondlab/contactlaw/parameters.hpp"
#include "bondlab/contactlaw/test_type.hpp"

namespace bondlab::contactlaw {

struct EffectParameter {
  std::string name;
  std::string unit;  // SI unit, "" for dimensionless
  double lower = 0.0;
  double upper = 0.0;
  double zero = 0.0;     // the value at which the effect vanishes
  double typical = 0.0;  // a value that makes the effect visible, for starting fits
  std::string description;
  // Names of the choices when the parameter picks one of them (the value is the choice's index;
  // law files write the name): e.g. a distribution, "lognormal" or "weibull".
  std::vector<std::string> choices = {};
};

struct EffectHistoryVariable {
  std::string name;
  std::string unit;
  double initial = 0.0;  // its value at a fresh contact
  std::string description;
};

// The slot of one of an effect's parameters or history variables: what the declaration returns and
// the hooks index with, so that an effect's source names its values.
struct ParameterSlot {
  std::uint8_t index = 0;
};
struct HistorySlot {
  std::uint8_t index = 0;
};

// An effect's parameter values, in declaration order.
class EffectValues {
 public:
  EffectValues() = default;
  explicit EffectValues(std::span<const double> values) : values_(values) {}
  [[nodiscard]] double operator[](ParameterSlot p) const { return values_[p.index]; }
  [[nodiscard]] std::span<const double> all() const { return values_; }

 private:
  std::span<const double> values_;
};

// An effect's own history at one contact, in declaration order (read-only in the hooks that
// compute forces; written in the hooks that update it).
template <class T>
class BasicEffectHistory {
 public:
  BasicEffectHistory() = default;
  explicit BasicEffectHistory(std::span<T> slots) : slots_(slots) {}
  [[nodiscard]] T& operator[](HistorySlot h) const { return slots_[h.index]; }
  [[nodiscard]] std::size_t size() const { return slots_.size(); }

 private:
  std::span<T> slots_;
};
using EffectHistory = BasicEffectHistory<const double>;
using MutableEffectHistory = BasicEffectHistory<double>;

// What a hook sees of its own effect at this contact.
struct Own {
  EffectValues values;
  EffectHistory history;
};
struct OwnMutable {
  EffectValues values;
  MutableEffectHistory history;
};

// ---- the hooks' contexts: what the law has computed so far and what it depends on
struct ElasticNormal {  // an intact bond's normal force
  double force;         // k_t·u_n in tension, k_c·u_n in compression (after earlier effects) [N]
  double u_n;           // normal displacement, compression positive [m]
  const BondParameters& law;
};
struct ElasticShear {  // an intact bond's shear force
  double force;        // k_s·u_e (after earlier effects) [N]
  double u_e;          // elastic shear displacement [m]
  double f_n;          // normal force [N]
  double peak;         // the peak strength R_sb at f_n [N]
  const BondParameters& law;
};
struct PeakShear {  // an intact bond's peak shear strength
  double strength;  // R_sb at f_n (Eq. 1, after earlier effects) [N]
  double f_n;
  const BondParameters& law;
};
struct ResidualShear {  // what a contact without bond carries in shear
  double strength;      // R_sbr (μF_n, after earlier effects) [N]
  double f_n;
  double slip;  // slip path under load since the bond broke in shear [m]
  const BondParameters& law;
};
struct PostPeakShear {  // the shear strength of a bond that broke in shear
  double limit;         // so far (the residual in the base law: the drop is instantaneous) [N]
  double peak;          // the strength it broke at [N]
  double residual;      // R_sbr at f_n [N]
  double slip;          // since the break [m]
  double f_n;
  const BondParameters& law;
};
struct PostCrushNormal {  // a crushed bond's normal force
  double force;           // k_c·u_n [N]
  double closure;         // beyond the crushing point [m]
  const BondParameters& law;
};
struct PostBreakTension {  // the tension a bond still carries after its tensile break
  double tension;          // so far (base law: none) [N]
  double opening;          // beyond the break [m]
  const BondParameters& law;
};
struct Rolling {       // the rolling direction of a contact
  bool bonded;         // an intact bond (else broken, crushed or never bonded)
  double f_n;          // normal force [N]
  double mean_radius;  // r̄ = (r_i + r_j)/2 of the contact [m]
  const BondParameters& law;
};
struct Increment {            // one update of a contact, after the law computed it
  double du_n, du_s, dtheta;  // the increments [m, m, rad]
  double f_n, f_s, moment;    // the forces after it [N, N, N·m]
  bool bonded;                // still an intact bond
  bool broke;                 // the bond failed in this increment
  const BondParameters& law;
};
struct BondFormation {    // a bond forms at a contact
  std::uint64_t contact;  // the contact's identity (DEM: the pair; rod tests: the specimen)
  const BondParameters& law;
};

// The force hooks, by name: an effect list calls each hook only on the effects that override it
// (make_effect finds them at compile time), so that a law with a few effects pays for the hooks
// they have, not for every hook of every effect.
enum class ForceHook : std::uint8_t {
  elastic_normal,
  elastic_shear,
  peak_shear,
  residual_shear,
  post_peak_shear,
  post_crush_normal,
  post_break_tension,
};
inline constexpr std::size_t kForceHookCount = 7;

class Effect;
template <class E, class... Args>
[[nodiscard]] std::unique_ptr<const Effect> make_effect(Args&&... args);

class Effect {
 public:
  virtual ~Effect() = default;
  Effect(const Effect&) = delete;
  Effect& operator=(const Effect&) = delete;

  [[nodiscard]] std::string_view name() const { return name_; }
  [[nodiscard]] std::string_view description() const { return description_; }
  [[nodiscard]] const std::vector<EffectParameter>& parameters() const { return parameters_; }
  [[nodiscard]] const std::vector<EffectHistoryVariable>& history_variables() const { return history_; }
  [[nodiscard]] const std::vector<CurveSegment>& acts_on() const { return acts_on_; }
  // Whether the effect acts in the rolling direction (a contact moment): a driver without rotation
  // refuses it by name.
  [[nodiscard]] bool uses_rotation() const { return uses_rotation_; }
  // Whether the rod diagnosis may fit it as a candidate explanation of a misfit (an effect that
  // draws a random property per bond, say, explains nothing in one specimen's curve).
  [[nodiscard]] bool fitted_as_candidate() const { return fitted_as_candidate_; }
  // Whether the effect scales a bond's strengths (strength_factor).
  [[nodiscard]] bool scales_strength() const { return scales_strength_; }
  // Whether the effect overrides a force hook: known for an effect made by make_effect (the
  // registry's way), assumed for any other (an effect built by hand still acts everywhere it may).
  [[nodiscard]] bool overrides(ForceHook hook) const {
    return (force_hooks_ >> static_cast<unsigned>(hook)) & 1u;
  }

  // Checks a set of values beyond each parameter's bounds (combinations); returns what is wrong, or
  // "" when they are fine.
  [[nodiscard]] virtual std::string check(const EffectValues& values) const {
    (void)values;
    return "";
  }

  // ---- hooks: all default to "no change" -------------------------------------------------
  [[nodiscard]] virtual double elastic_normal(const ElasticNormal& at, const Own&) const { return at.force; }
  [[nodiscard]] virtual double elastic_shear(const ElasticShear& at, const Own&) const { return at.force; }
  [[nodiscard]] virtual double peak_shear(const PeakShear& at, const Own&) const { return at.strength; }
  [[nodiscard]] virtual double residual_shear(const ResidualShear& at, const Own&) const {
    return at.strength;
  }
  [[nodiscard]] virtual double post_peak_shear(const PostPeakShear& at, const Own&) const { return at.limit; }
  [[nodiscard]] virtual double post_crush_normal(const PostCrushNormal& at, const Own&) const {
    return at.force;
  }
  [[nodiscard]] virtual double post_break_tension(const PostBreakTension& at, const Own&) const {
    return at.tension;
  }
  // The rolling direction (effects that declare uses_rotation()). The rolling spring's stiffness
  // k_r [N·m/rad] (the largest of the effects'; 0: no rolling resistance) ...
  [[nodiscard]] virtual double rolling_stiffness(const Rolling& at, const Own&) const {
    (void)at;
    return 0.0;
  }
  // ... the peak moment M_b of an intact bond, which fails where (F_s/R_sb)² + (M/M_b)² > 1 (the
  // smallest of the effects'; +inf: the moment does not enter the failure criterion) ...
  [[nodiscard]] virtual double peak_moment(const Rolling& at, const Own&) const {
    (void)at;
    return std::numeric_limits<double>::infinity();
  }
  // ... a lower bound of that peak moment at the same F_n, which the law compares with first so
  // that an intact bond far from its envelope needs neither power law (Eq. 1's R_sb, a peak moment of
  // Eq. 1's form). The peak moment itself by default (exact, no cheaper); an effect whose
  // peak_moment is costly gives a cheaper bound that holds in floating point too ...
  [[nodiscard]] virtual double peak_moment_floor(const Rolling& at, const Own& own) const {
    return peak_moment(at, own);
  }
  // ... and the largest moment a contact without bond carries (the largest of the effects').
  [[nodiscard]] virtual double rolling_limit(const Rolling& at, const Own&) const {
    (void)at;
    return 0.0;
  }
  // The factor on every strength of an intact bond (R_tb, R_s0, R_cb, M_b): the product of the
  // effects' factors.
  [[nodiscard]] virtual double strength_factor(const Own&) const { return 1.0; }

  // ---- history: the hooks that write it
  // When a bond forms at a contact (its history starts from the declared initial values).
  virtual void on_bond_formed(const BondFormation& at, const OwnMutable& own) const { (void)at, (void)own; }
  // After every update of a contact.
  virtual void after_increment(const Increment& at, const OwnMutable& own) const { (void)at, (void)own; }

 protected:
  Effect(std::string name, std::string description)
      : name_(std::move(name)), description_(std::move(description)) {}
  // Declarations, made in the constructor.
  ParameterSlot parameter(EffectParameter declaration) {
    parameters_.push_back(std::move(declaration));
    return {static_cast<std::uint8_t>(parameters_.size() - 1)};
  }
  HistorySlot history(EffectHistoryVariable declaration) {
    history_.push_back(std::move(declaration));
    return {static_cast<std::uint8_t>(history_.size() - 1)};
  }
  void acts_on(TestType test, CurveBranch branch) { acts_on_.push_back({test, branch}); }
  void uses_rotation_direction() { uses_rotation_ = true; }
  void not_a_fit_candidate() { fitted_as_candidate_ = false; }
  void scales_bond_strength() { scales_strength_ = true; }

 private:
  std::string name_, description_;
  std::vector<EffectParameter> parameters_;
  std::vector<EffectHistoryVariable> history_;
  std::vector<CurveSegment> acts_on_;
  bool uses_rotation_ = false;
  bool fitted_as_candidate_ = true;
  bool scales_strength_ = false;
  std::uint32_t force_hooks_ = (1u << kForceHookCount) - 1;  // see overrides()

  template <class E, class... Args>
  friend std::unique_ptr<const Effect> make_effect(Args&&... args);
};

namespace detail {
// The force hooks E (or a class between it and Effect) declares: its member's type names that class
// instead of Effect. Evaluated where the effect's type is complete, at make_effect.
template <class E>
[[nodiscard]] constexpr std::uint32_t overridden_force_hooks() {
  std::uint32_t mask = 0;
  const auto mark = [&mask](bool overridden, ForceHook hook) {
    if (overridden) mask |= 1u << static_cast<unsigned>(hook);
  };
  mark(!std::is_same_v<decltype(&E::elastic_normal), decltype(&Effect::elastic_normal)>,
       ForceHook::elastic_normal);
  mark(!std::is_same_v<decltype(&E::elastic_shear), decltype(&Effect::elastic_shear)>,
       ForceHook::elastic_shear);
  mark(!std::is_same_v<decltype(&E::peak_shear), decltype(&Effect::peak_shear)>, ForceHook::peak_shear);
  mark(!std::is_same_v<decltype(&E::residual_shear), decltype(&Effect::residual_shear)>,
       ForceHook::residual_shear);
  mark(!std::is_same_v<decltype(&E::post_peak_shear), decltype(&Effect::post_peak_shear)>,
       ForceHook::post_peak_shear);
  mark(!std::is_same_v<decltype(&E::post_crush_normal), decltype(&Effect::post_crush_normal)>,
       ForceHook::post_crush_normal);
  mark(!std::is_same_v<decltype(&E::post_break_tension), decltype(&Effect::post_break_tension)>,
       ForceHook::post_break_tension);
  return mask;
}
}  // namespace detail

// Makes an effect of type E knowing which force hooks it overrides: how built-in and registered
// effects are made.
template <class E, class... Args>
std::unique_ptr<const Effect> make_effect(Args&&... args) {
  static_assert(std::is_base_of_v<Effect, E>, "an effect derives from bondlab::contactlaw::Effect");
  auto effect = std::make_unique<E>(std::forward<Args>(args)...);
  effect->force_hooks_ = detail::overridden_force_hooks<E>();
  return effect;
}

}  // namespace bondlab::contactlaw
