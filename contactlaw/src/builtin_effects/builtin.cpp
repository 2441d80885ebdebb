#include "builtin.hpp"

#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::contactlaw {

void add_builtin_effects(EffectRegistry& registry) {
  // The three the paper describes but its simple law neglects (Section 2), then the others.
  registry.add(builtin::shear_softening());
  registry.add(builtin::crush_restiffening());
  registry.add(builtin::prepeak_nonlinearity());
  registry.add(builtin::normal_stiffening());
  registry.add(builtin::residual_cohesion());
  registry.add(builtin::tension_softening());
  registry.add(builtin::tensile_shear_weakening());
  registry.add(builtin::seating_slack());
  registry.add(builtin::slip_weakening_friction());
  // The two the paper names as missing from its simple model (Sections 2 and 3.2), and the
  // rolling resistance of contacts without bond.
  registry.add(builtin::bond_rolling());
  registry.add(builtin::rolling_friction());
  registry.add(builtin::strength_scatter());
}

}  // namespace bondlab::contactlaw
