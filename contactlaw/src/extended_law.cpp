#include "bondlab/contactlaw/extended_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::contactlaw {
namespace {

std::string out_of_bounds(const Effect& effect, const EffectParameter& parameter, double value) {
  std::ostringstream text;
  text << "effect " << effect.name() << ": " << parameter.name << " = " << value
       << " lies outside its bounds [" << parameter.lower << ", " << parameter.upper << "]"
       << (parameter.unit.empty() ? "" : " ") << parameter.unit;
  return text.str();
}

void check_values(const ActiveEffect& active) {
  const Effect& effect = *active.effect;
  const auto& table = effect.parameters();
  if (active.values.size() != table.size()) {
    throw std::invalid_argument("effect " + std::string(effect.name()) + " takes " +
                                std::to_string(table.size()) + " parameters, got " +
                                std::to_string(active.values.size()));
  }
  for (std::size_t i = 0; i < table.size(); ++i) {
    const double v = active.values[i];
    if (!(v >= table[i].lower && v <= table[i].upper))
      throw std::invalid_argument(out_of_bounds(effect, table[i], v));
  }
  if (const auto problem = effect.check(EffectValues(active.values)); !problem.empty()) {
    throw std::invalid_argument("effect " + std::string(effect.name()) + ": " + problem);
  }
}

}  // namespace

EffectList::EffectList(std::vector<ActiveEffect> effects) : effects_(std::move(effects)) {
  for (const auto& active : effects_) {
    if (active.effect == nullptr) throw std::invalid_argument("null effect");
    check_values(active);
    offsets_.push_back(history_size_);
    sizes_.push_back(active.effect->history_variables().size());
    history_size_ += sizes_.back();
    rolling_ = rolling_ || active.effect->uses_rotation();
    writes_history_ = writes_history_ || sizes_.back() > 0;
    scatters_ = scatters_ || active.effect->scales_strength();
  }
  if (effects_.size() > std::numeric_limits<std::uint8_t>::max())
    throw std::invalid_argument("a law takes at most 255 effects");
  for (std::size_t hook = 0; hook < kForceHookCount; ++hook) {
    for (std::size_t e = 0; e < effects_.size(); ++e) {
      if (effect(e)->overrides(static_cast<ForceHook>(hook)))
        by_hook_[hook].push_back(static_cast<std::uint8_t>(e));
    }
  }
  if (history_size_ > kEffectHistoryCapacity) {
    std::string names;
    for (const auto& active : effects_)
      if (!active.effect->history_variables().empty())
        names += (names.empty() ? "" : ", ") + std::string(active.effect->name());
    throw std::invalid_argument("the effects " + names + " keep " + std::to_string(history_size_) +
                                " history values per contact; a contact holds at most " +
                                std::to_string(kEffectHistoryCapacity));
  }
}

std::vector<std::string> EffectList::history_names() const {
  std::vector<std::string> names;
  for (const auto& active : effects_)
    for (const auto& variable : active.effect->history_variables())
      names.push_back(std::string(active.effect->name()) + "." + variable.name);
  return names;
}

double EffectList::rolling_stiffness(bool bonded, double f_n, double mean_radius, const BondParameters& p,
                                     const State& s) const {
  double k_r = 0.0;
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    if (effect(e)->uses_rotation())
      k_r = std::max(k_r, effect(e)->rolling_stiffness({bonded, f_n, mean_radius, p}, own(e, s)));
  }
  return k_r;
}

double EffectList::peak_moment(double f_n, double mean_radius, const BondParameters& p,
                               const State& s) const {
  double m_b = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    if (effect(e)->uses_rotation())
      m_b = std::min(m_b, effect(e)->peak_moment({true, f_n, mean_radius, p}, own(e, s)));
  }
  return m_b;
}

double EffectList::peak_moment_floor(double f_n, double mean_radius, const BondParameters& p,
                                     const State& s) const {
  double m_b = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    if (effect(e)->uses_rotation())
      m_b = std::min(m_b, effect(e)->peak_moment_floor({true, f_n, mean_radius, p}, own(e, s)));
  }
  return m_b;
}

double EffectList::rolling_limit(double f_n, double mean_radius, const BondParameters& p,
                                 const State& s) const {
  double limit = 0.0;
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    if (effect(e)->uses_rotation())
      limit = std::max(limit, effect(e)->rolling_limit({false, f_n, mean_radius, p}, own(e, s)));
  }
  return limit;
}

double EffectList::largest_rolling_stiffness(const BondParameters& p) const {
  if (!rolling_) return 0.0;
  State fresh;
  initialise(fresh);
  return std::max(rolling_stiffness(true, 0.0, 0.0, p, fresh), rolling_stiffness(false, 0.0, 0.0, p, fresh));
}

void EffectList::initialise(State& s) const {
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    const auto& variables = effect(e)->history_variables();
    for (std::size_t v = 0; v < variables.size(); ++v) s.history[offsets_[e] + v] = variables[v].initial;
  }
}

void EffectList::bond_formed(State& s, std::uint64_t contact, const BondParameters& p) const {
  initialise(s);
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    if (sizes_[e] > 0) effect(e)->on_bond_formed({contact, p}, own_mutable(e, s));
  }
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
    const auto& parameters = effect->parameters();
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
      if (!(value >= parameters[i].lower && value <= parameters[i].upper))
        throw InputError({source, 0, 0}, out_of_bounds(*effect, parameters[i], value));
      active.values[i] = value;
    }
    if (const auto problem = effect->check(EffectValues(active.values)); !problem.empty())
      throw InputError({source, 0, 0}, "effect " + name + ": " + problem);
    out.push_back(std::move(active));
  }
  return out;
}

std::map<std::string, std::map<std::string, double>> effects_table(const std::vector<ActiveEffect>& effects) {
  std::map<std::string, std::map<std::string, double>> table;
  for (const auto& active : effects) {
    const auto& parameters = active.effect->parameters();
    auto& entry = table[std::string(active.effect->name())];
    for (std::size_t i = 0; i < parameters.size(); ++i) entry[parameters[i].name] = active.values[i];
  }
  return table;
}

std::vector<std::string> parse_effect_list(const std::string& text, const std::string& what) {
  if (text.empty()) return {};
  std::vector<std::string> names;
  std::stringstream stream(text);
  std::string name;
  const auto& registry = EffectRegistry::instance();
  while (std::getline(stream, name, ',')) {
    if (registry.find(name) == nullptr) {
      throw InputError(what + ": unknown effect '" + name + "'; known: " + registry.names());
    }
    names.push_back(name);
  }
  return names;
}

template class Law<EffectList>;

}  // namespace bondlab::contactlaw
