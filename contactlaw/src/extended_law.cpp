#include "bondlab/contactlaw/extended_law.hpp"

#include <sstream>
#include <stdexcept>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::contactlaw {

EffectList::EffectList(std::vector<ActiveEffect> effects) : effects_(std::move(effects)) {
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
