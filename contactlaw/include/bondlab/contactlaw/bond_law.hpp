#pragma once
// The base bond contact law of the paper (Section 3.1): the one state machine of law.hpp without
// effects. See law.hpp for the physics and the choices where the paper is silent.

#include "bondlab/contactlaw/law.hpp"

namespace bondlab::contactlaw {

using BondLaw = Law<NoEffects>;

}  // namespace bondlab::contactlaw
