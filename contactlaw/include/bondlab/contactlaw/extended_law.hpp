#pragma once
// The base law extended by effects. Same interface as BondLaw (State, initial_state(),
// parameters(), update()), so virtual rod tests, simulate_curve and the fitter run it unchanged.
// With no effects, or with every effect parameter at its zero value, it reproduces BondLaw.
//
// Its state carries what the hooks need beyond BondState: the elastic shear displacement of the
// intact bond (the hooks see total, not incremental, elastic quantities, so a non-linear elastic
// branch is path-independent), the slip path length since a shear break, and the normal
// displacement at which the bond broke or was crushed.

#include <map>
#include <string>
#include <vector>

#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/effect.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::contactlaw {

struct ActiveEffect {
  const Effect* effect = nullptr;
  std::vector<double> values;  // in effect->parameters() order
};

struct ExtendedState {
  double u_n = 0.0;            // normal displacement, compression positive [m]
  double u_e = 0.0;            // elastic shear displacement of the intact bond [m]
  double f_s = 0.0;            // shear force [N]
  double slip = 0.0;           // slip path length since the bond broke in shear [m]
  double u_n_at_event = 0.0;   // normal displacement at the tensile break or at crushing [m]
  double peak_at_break = 0.0;  // shear strength the bond broke at [N]
  BondStatus status = BondStatus::intact;
};

class ExtendedLaw {
 public:
  using State = ExtendedState;

  ExtendedLaw(const BondParameters& base, std::vector<ActiveEffect> effects);  // validates bounds

  [[nodiscard]] const BondParameters& parameters() const noexcept { return p_; }
  [[nodiscard]] const std::vector<ActiveEffect>& effects() const noexcept { return effects_; }
  [[nodiscard]] State initial_state() const noexcept {
    State s;
    s.status = p_.R_tb > 0.0 ? BondStatus::intact : BondStatus::unbonded;
    return s;
  }
  ContactForces update(State& s, double du_n, double du_s) const;

  // Peak and residual shear strengths after the effects' strength hooks.
  [[nodiscard]] double peak_strength(double f_n) const;
  [[nodiscard]] double residual_strength(double f_n, double slip) const;

 private:
  BondParameters p_;
  std::vector<ActiveEffect> effects_;
};

// Effects named in a law file's [effects] table, looked up in the registry. Parameters not given
// take their zero value. Throws InputError for unknown effects or parameters, values out of bounds.
[[nodiscard]] std::vector<ActiveEffect> effects_from(
    const std::map<std::string, std::map<std::string, double>>& table, const std::string& source);
[[nodiscard]] std::map<std::string, std::map<std::string, double>> effects_table(
    const std::vector<ActiveEffect>& effects);

}  // namespace bondlab::contactlaw
