#pragma once
// Effects: small, named extensions of the base bond law. An effect is one class that says
//   * what it is: a name, one sentence of physics, its parameters (name, unit, bounds, the zero
//     value that gives back the base law exactly, a typical value to start a fit from), and the
//     branches of the rod-test curves it acts on;
//   * how it changes the law: it overrides one or more hooks below; each hook receives the
//     quantity the base law (and the effects before it) computed and returns the modified one.
// The hooks are the places where the paper's simple law makes a choice — the elastic branches,
// the strengths, what happens after a break or after crushing — so an effect changes the physics
// at one place and leaves the state machine (intact, broken, crushed) to ExtendedLaw.
//
// Effects are registered once (effect_registry.hpp) and seen by `diagnose`, `calibrate --effects`
// and `rodtest --effect`. The base BondLaw stays the fast, effect-free law of the DEM.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/parameters.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::contactlaw {

struct EffectParameter {
  std::string name;
  std::string unit;  // SI unit, "" for dimensionless
  double lower = 0.0;
  double upper = 0.0;
  double zero = 0.0;     // the value at which the effect vanishes
  double typical = 0.0;  // a value that makes the effect visible, for starting fits
  std::string description;
};

// A branch of a rod-test curve, as the curve analysis names them.
struct CurveBranch {
  TestType test;
  std::string_view branch;  // "pre_peak", "peak", "post_peak", "residual", "elastic", "post_crush"
};

using EffectValues = std::span<const double>;  // an effect's parameter values, in parameters() order

class Effect {
 public:
  virtual ~Effect() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual std::string_view description() const = 0;
  [[nodiscard]] virtual std::vector<EffectParameter> parameters() const = 0;
  [[nodiscard]] virtual std::vector<CurveBranch> acts_on() const = 0;

  // ---- hooks: all default to "no change" -------------------------------------------------
  // Normal force of an intact bond at normal displacement u_n (compression positive), given the
  // linear force k_t·u_n or k_c·u_n.
  [[nodiscard]] virtual double elastic_normal(double f_linear, double u_n, const BondParameters&,
                                              EffectValues) const {
    (void)u_n;
    return f_linear;
  }
  // Shear force of an intact bond at elastic shear displacement u_e, given the linear force
  // k_s·u_e, the normal force and the peak strength in force at that normal force.
  [[nodiscard]] virtual double elastic_shear(double f_linear, double u_e, double f_n, double peak,
                                             const BondParameters&, EffectValues) const {
    (void)u_e, (void)f_n, (void)peak;
    return f_linear;
  }
  // Peak shear strength R_sb of an intact bond at normal force f_n.
  [[nodiscard]] virtual double peak_shear(double r_sb, double f_n, const BondParameters&,
                                          EffectValues) const {
    (void)f_n;
    return r_sb;
  }
  // Residual shear strength R_sbr of a contact without bond, after `slip` of sliding since the break.
  [[nodiscard]] virtual double residual_shear(double r_sbr, double f_n, double slip, const BondParameters&,
                                              EffectValues) const {
    (void)f_n, (void)slip;
    return r_sbr;
  }
  // Shear strength of a bond that broke in shear, `slip` after the break, given the limit so far
  // (the residual in the base law: the drop is instantaneous) and the peak it broke at.
  [[nodiscard]] virtual double post_peak_shear(double limit, double peak, double residual, double slip,
                                               double f_n, const BondParameters&, EffectValues) const {
    (void)peak, (void)residual, (void)slip, (void)f_n;
    return limit;
  }
  // Normal force of a crushed bond `closure` beyond the crushing point, given the linear k_c·u_n.
  [[nodiscard]] virtual double post_crush_normal(double f_linear, double closure, const BondParameters&,
                                                 EffectValues) const {
    (void)closure;
    return f_linear;
  }
  // Tension still carried by a bond `opening` beyond its tensile break (base law: none, 0).
  [[nodiscard]] virtual double post_break_tension(double tension, double opening, const BondParameters&,
                                                  EffectValues) const {
    (void)opening;
    return tension;
  }
};

}  // namespace bondlab::contactlaw
