#include "bondlab/contactlaw/effect_registry.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "bondlab/contactlaw/law.hpp"

namespace bondlab::contactlaw {
namespace {

// An effect's declarations must make a usable table: names unique and without separators, bounds
// ordered and holding the zero and typical values, a choice's bounds its indices, history that fits a
// contact with finite initial values.
void check_declarations(const Effect& effect) {
  const std::string name(effect.name());
  const auto refuse = [&](const std::string& why) {
    throw std::invalid_argument("effect '" + name + "': " + why);
  };
  std::set<std::string> seen;
  for (const auto& parameter : effect.parameters()) {
    if (parameter.name.empty() || parameter.name.find_first_of(" ,=.\"") != std::string::npos)
      refuse("parameter name '" + parameter.name + "' must be non-empty without spaces, commas, dots or '='");
    if (!seen.insert(parameter.name).second) refuse("parameter " + parameter.name + " declared twice");
    if (!(parameter.lower <= parameter.zero && parameter.zero <= parameter.upper) ||
        !(parameter.lower <= parameter.typical && parameter.typical <= parameter.upper)) {
      refuse("parameter " + parameter.name + " has its zero or typical value outside its bounds");
    }
    if (!parameter.choices.empty() &&
        (parameter.lower != 0.0 || parameter.upper != static_cast<double>(parameter.choices.size() - 1))) {
      refuse("choice parameter " + parameter.name + " must have the bounds [0, choices - 1]");
    }
  }
  const auto& history = effect.history_variables();
  if (history.size() > kEffectHistoryCapacity)
    refuse("declares " + std::to_string(history.size()) + " history variables; a contact holds " +
           std::to_string(kEffectHistoryCapacity));
  std::set<std::string> variables;
  for (const auto& variable : history) {
    if (variable.name.empty() || !variables.insert(variable.name).second)
      refuse("history variable '" + variable.name + "' is unnamed or declared twice");
    if (!std::isfinite(variable.initial))
      refuse("history variable " + variable.name + " has no finite initial value");
  }
}

}  // namespace

EffectRegistry::EffectRegistry() { add_builtin_effects(*this); }

EffectRegistry& EffectRegistry::instance() {
  static EffectRegistry registry;
  return registry;
}

void EffectRegistry::add(std::unique_ptr<const Effect> effect) {
  if (!effect) throw std::invalid_argument("null effect");
  const std::string name(effect->name());
  if (name.empty() || name.find_first_of(" ,=.\"") != std::string::npos) {
    throw std::invalid_argument("effect name '" + name +
                                "' must be non-empty without spaces, commas, dots or '='");
  }
  if (find(name) != nullptr) throw std::invalid_argument("effect '" + name + "' registered twice");
  check_declarations(*effect);
  effects_.push_back(std::move(effect));
}

const Effect* EffectRegistry::find(std::string_view name) const {
  for (const auto& effect : effects_) {
    if (effect->name() == name) return effect.get();
  }
  return nullptr;
}

std::vector<const Effect*> EffectRegistry::all() const {
  std::vector<const Effect*> out;
  out.reserve(effects_.size());
  for (const auto& effect : effects_) out.push_back(effect.get());
  return out;
}

std::string EffectRegistry::names() const {
  std::string out;
  for (const auto& effect : effects_) out += (out.empty() ? "" : ", ") + std::string(effect->name());
  return out;
}

}  // namespace bondlab::contactlaw
