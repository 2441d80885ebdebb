#pragma once
// Factories of the effects that ship with bondlab, one per file in this directory.
#include <memory>

#include "bondlab/contactlaw/effect.hpp"

namespace bondlab::contactlaw::builtin {
std::unique_ptr<const Effect> shear_softening();
std::unique_ptr<const Effect> crush_restiffening();
std::unique_ptr<const Effect> prepeak_nonlinearity();
std::unique_ptr<const Effect> normal_stiffening();
std::unique_ptr<const Effect> residual_cohesion();
std::unique_ptr<const Effect> tension_softening();
std::unique_ptr<const Effect> tensile_shear_weakening();
std::unique_ptr<const Effect> seating_slack();
std::unique_ptr<const Effect> slip_weakening_friction();
std::unique_ptr<const Effect> bond_rolling();
std::unique_ptr<const Effect> rolling_friction();
std::unique_ptr<const Effect> strength_scatter();
}  // namespace bondlab::contactlaw::builtin
