#include "bondlab/contactlaw/extended_law.hpp"

#include <cmath>
#include <stdexcept>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::contactlaw {

ExtendedLaw::ExtendedLaw(const BondParameters& base, std::vector<ActiveEffect> effects)
    : p_(base), effects_(std::move(effects)) {
  validate(p_);
  for (const auto& active : effects_) {
    if (active.effect == nullptr) throw std::invalid_argument("null effect");
    const auto table = active.effect->parameters();
    if (active.values.size() != table.size()) {
      throw std::invalid_argument("effect " + std::string(active.effect->name()) + " takes " +
                                  std::to_string(table.size()) + " parameters, got " +
                                  std::to_string(active.values.size()));
    }
    for (std::size_t i = 0; i < table.size(); ++i) {
      const double v = active.values[i];
      if (!(v >= table[i].lower && v <= table[i].upper)) {
        throw std::invalid_argument("effect " + std::string(active.effect->name()) + ": " + table[i].name +
                                    " = " + std::to_string(v) + " lies outside [" +
                                    std::to_string(table[i].lower) + ", " + std::to_string(table[i].upper) +
                                    "]");
      }
    }
  }
}

double ExtendedLaw::peak_strength(double f_n) const {
  double r = peak_shear_strength(p_, f_n);
  for (const auto& e : effects_) r = e.effect->peak_shear(r, f_n, p_, e.values);
  return std::fmax(r, 0.0);
}

double ExtendedLaw::residual_strength(double f_n, double slip) const {
  double r = residual_shear_strength(p_, f_n);
  for (const auto& e : effects_) r = e.effect->residual_shear(r, f_n, slip, p_, e.values);
  return std::fmax(r, 0.0);
}

ContactForces ExtendedLaw::update(State& s, double du_n, double du_s) const {
  s.u_n += du_n;
  const double u_n = s.u_n;

  // ---- normal
  double f_n = 0.0;
  switch (s.status) {
    case BondStatus::intact: {
      f_n = u_n >= 0.0 ? p_.k_c * u_n : p_.k_t * u_n;
      for (const auto& e : effects_) f_n = e.effect->elastic_normal(f_n, u_n, p_, e.values);
      if (f_n < -p_.R_tb) {
        s.status = BondStatus::broken_tension;
        s.u_n_at_event = u_n;
        double tension = 0.0;
        for (const auto& e : effects_) tension = e.effect->post_break_tension(tension, 0.0, p_, e.values);
        f_n = -std::fmax(tension, 0.0);
      } else if (f_n > p_.R_cb) {
        s.status = BondStatus::crushed;
        s.u_n_at_event = u_n;
      }
      break;
    }
    case BondStatus::crushed:
      if (u_n > 0.0) {
        f_n = p_.k_c * u_n;
        const double closure = u_n - s.u_n_at_event;
        for (const auto& e : effects_) f_n = e.effect->post_crush_normal(f_n, closure, p_, e.values);
        f_n = std::fmax(f_n, 0.0);
      }
      break;
    case BondStatus::broken_tension:
      if (u_n > 0.0) {
        f_n = p_.k_c * u_n;
      } else {
        const double opening = std::fmax(s.u_n_at_event - u_n, 0.0);
        double tension = 0.0;
        for (const auto& e : effects_) tension = e.effect->post_break_tension(tension, opening, p_, e.values);
        f_n = -std::fmax(tension, 0.0);
      }
      break;
    case BondStatus::broken_shear:
    case BondStatus::unbonded: f_n = u_n > 0.0 ? p_.k_c * u_n : 0.0; break;
  }

  // ---- shear
  if (s.status == BondStatus::intact) {
    s.u_e += du_s;
    const double peak = peak_strength(f_n);
    double f_s = p_.k_s * s.u_e;
    for (const auto& e : effects_) f_s = e.effect->elastic_shear(f_s, s.u_e, f_n, peak, p_, e.values);
    if (std::fabs(f_s) > peak) {
      s.status = BondStatus::broken_shear;
      s.peak_at_break = peak;
      // The part of this increment beyond the peak is already slip (linear estimate), so that a
      // softening branch does not lag by one increment.
      s.slip = (std::fabs(f_s) - peak) / p_.k_s;
      const double residual = residual_strength(f_n, s.slip);
      double limit = residual;
      for (const auto& e : effects_) {
        limit = e.effect->post_peak_shear(limit, peak, residual, s.slip, f_n, p_, e.values);
      }
      if (f_n <= 0.0 && limit <= 0.0) {  // the tension the bond carried is released with it
        f_n = 0.0;
        f_s = 0.0;
      } else {
        f_s = std::copysign(std::fmax(limit, 0.0), f_s);
      }
    }
    s.f_s = f_s;
    return {f_n, f_s};
  }
  if (s.status == BondStatus::broken_shear) s.slip += std::fabs(du_s);
  double limit = residual_strength(f_n, s.slip);
  if (s.status == BondStatus::broken_shear) {
    const double residual = limit;
    for (const auto& e : effects_) {
      limit = e.effect->post_peak_shear(limit, s.peak_at_break, residual, s.slip, f_n, p_, e.values);
    }
    limit = std::fmax(limit, 0.0);
  }
  if (f_n <= 0.0 && s.status != BondStatus::broken_shear) limit = 0.0;  // an open contact carries no shear
  double f_s = s.f_s + p_.k_s * du_s;
  if (std::fabs(f_s) > limit) f_s = std::copysign(limit, f_s);
  s.f_s = f_s;
  return {f_n, f_s};
}

std::vector<ActiveEffect> effects_from(const std::map<std::string, std::map<std::string, double>>& table,
                                       const std::string& source) {
  std::vector<ActiveEffect> out;
  const auto& registry = EffectRegistry::instance();
  for (const auto& [name, settings] : table) {
    const Effect* effect = registry.find(name);
    if (effect == nullptr) {
      throw InputError({source, 0, 0}, "unknown effect '" + name + "'; known effects: " + registry.names());
    }
    const auto parameters = effect->parameters();
    ActiveEffect active{effect, {}};
    for (const auto& parameter : parameters) active.values.push_back(parameter.zero);
    for (const auto& [key, value] : settings) {
      std::size_t i = 0;
      while (i < parameters.size() && parameters[i].name != key) ++i;
      if (i == parameters.size()) {
        std::string known;
        for (const auto& parameter : parameters) known += (known.empty() ? "" : ", ") + parameter.name;
        throw InputError({source, 0, 0},
                         "effect " + name + " has no parameter '" + key + "' (it has " + known + ")");
      }
      if (!(value >= parameters[i].lower && value <= parameters[i].upper)) {
        throw InputError({source, 0, 0}, "effect " + name + ": " + key + " = " + std::to_string(value) +
                                             " lies outside its bounds [" +
                                             std::to_string(parameters[i].lower) + ", " +
                                             std::to_string(parameters[i].upper) + "] " + parameters[i].unit);
      }
      active.values[i] = value;
    }
    out.push_back(std::move(active));
  }
  return out;
}

std::map<std::string, std::map<std::string, double>> effects_table(const std::vector<ActiveEffect>& effects) {
  std::map<std::string, std::map<std::string, double>> table;
  for (const auto& active : effects) {
    const auto parameters = active.effect->parameters();
    auto& entry = table[std::string(active.effect->name())];
    for (std::size_t i = 0; i < parameters.size(); ++i) entry[parameters[i].name] = active.values[i];
  }
  return table;
}

}  // namespace bondlab::contactlaw
