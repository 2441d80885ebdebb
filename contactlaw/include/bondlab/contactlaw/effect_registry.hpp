#pragma once
// The one registry of effects. Built-in effects are added on first use; an effect of your own is
// one .cpp file in user_effects/ at the repository root (compiled into the bondlab program) with
//
//   const bool registered = bondlab::contactlaw::register_effect<MyEffect>();
//
// See docs/effects.md.

#include <memory>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/effect.hpp"

namespace bondlab::contactlaw {

class EffectRegistry {
 public:
  static EffectRegistry& instance();
  // Throws std::invalid_argument for a duplicate name or an inconsistent parameter table.
  void add(std::unique_ptr<const Effect> effect);
  [[nodiscard]] const Effect* find(std::string_view name) const;
  [[nodiscard]] std::vector<const Effect*> all() const;  // in registration order
  [[nodiscard]] std::string names() const;               // "a, b, c" for messages

 private:
  EffectRegistry();
  std::vector<std::unique_ptr<const Effect>> effects_;
};

template <class E>
bool register_effect() {
  EffectRegistry::instance().add(make_effect<E>());
  return true;
}

// Adds the effects that ship with bondlab (called by the registry itself).
void add_builtin_effects(EffectRegistry& registry);

}  // namespace bondlab::contactlaw
