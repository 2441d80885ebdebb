#include "bondlab/contactlaw/effect_registry.hpp"

#include <stdexcept>

namespace bondlab::contactlaw {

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
  for (const auto& parameter : effect->parameters()) {
    if (!(parameter.lower <= parameter.zero && parameter.zero <= parameter.upper) ||
        !(parameter.lower <= parameter.typical && parameter.typical <= parameter.upper)) {
      throw std::invalid_argument("effect '" + name + "': parameter " + parameter.name +
                                  " has its zero or typical value outside its bounds");
    }
  }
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
