// Sliding polishes and grinds the broken cement surfaces: the residual friction decays with slip
// from μ towards μ(1 - d) over a slip scale lambda.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class SlipWeakeningFriction final : public Effect {
 public:
  SlipWeakeningFriction()
      : Effect("slip_weakening_friction",
               "the residual friction decays with slip, mu (1 - d (1 - exp(-slip / lambda))), as the broken "
               "surfaces polish") {
    d_ = parameter({"d", "", 0.0, 0.9, 0.0, 0.3, "fraction of the friction lost at large slip"});
    lambda_ = parameter({"lambda", "m", 1e-6, 5e-3, 1e-4, 1e-4, "slip scale of the decay"});
    acts_on(TestType::shear, CurveBranch::residual);
  }
  double residual_shear(const ResidualShear& at, const Own& own) const override {
    return at.strength * (1.0 - own.values[d_] * (1.0 - std::exp(-at.slip / own.values[lambda_])));
  }

 private:
  ParameterSlot d_, lambda_;
};
}  // namespace
std::unique_ptr<const Effect> slip_weakening_friction() { return make_effect<SlipWeakeningFriction>(); }
}  // namespace bondlab::contactlaw::builtin
