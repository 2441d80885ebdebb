// Sliding polishes and grinds the broken cement surfaces: the residual friction decays with slip
// from μ towards μ(1 - d) over a slip scale lambda.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class SlipWeakeningFriction final : public Effect {
 public:
  std::string_view name() const override { return "slip_weakening_friction"; }
  std::string_view description() const override {
    return "the residual friction decays with slip, mu (1 - d (1 - exp(-slip / lambda))), as the broken "
           "surfaces polish";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"d", "", 0.0, 0.9, 0.0, 0.3, "fraction of the friction lost at large slip"},
            {"lambda", "m", 1e-6, 5e-3, 1e-4, 1e-4, "slip scale of the decay"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::shear, "residual"}}; }
  double residual_shear(double r_sbr, double, double slip, const BondParameters&,
                        EffectValues v) const override {
    return r_sbr * (1.0 - v[0] * (1.0 - std::exp(-slip / v[1])));
  }
};
}  // namespace
std::unique_ptr<const Effect> slip_weakening_friction() { return std::make_unique<SlipWeakeningFriction>(); }
}  // namespace bondlab::contactlaw::builtin
