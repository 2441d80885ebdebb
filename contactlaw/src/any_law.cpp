#include "bondlab/contactlaw/any_law.hpp"

namespace bondlab::contactlaw {

AnyLaw make_law(const LawFile& law, const std::string& source) {
  if (law.effects.empty()) return BondLaw(law.parameters);
  return ExtendedLaw(law.parameters, effects_from(law.effects, source));
}

std::vector<ActiveEffect> effects_of(const AnyLaw& law) {
  if (const auto* extended = std::get_if<ExtendedLaw>(&law)) return extended->effects().list();
  return {};
}

}  // namespace bondlab::contactlaw
