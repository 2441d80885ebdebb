#pragma once
// A law as a driver receives it from a law file: the base law, or the base law extended by the
// file's [effects]. Drivers dispatch on it once (std::visit) and run a typed loop, so the base law
// keeps its effect-free code.

#include <string>
#include <variant>

#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::contactlaw {

using AnyLaw = std::variant<BondLaw, ExtendedLaw>;

// BondLaw when the file has no [effects], else ExtendedLaw with them (InputError naming `source`
// for unknown effects, parameters or values out of bounds).
[[nodiscard]] AnyLaw make_law(const LawFile& law, const std::string& source);

[[nodiscard]] inline const BondParameters& parameters_of(const AnyLaw& law) {
  return std::visit([](const auto& l) -> const BondParameters& { return l.parameters(); }, law);
}
// The effects of a law as a list ([] for the base law).
[[nodiscard]] std::vector<ActiveEffect> effects_of(const AnyLaw& law);

}  // namespace bondlab::contactlaw
