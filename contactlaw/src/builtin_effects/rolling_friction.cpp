// Rolling resistance of a contact without bond (after breakage, or never bonded), after Jiang, Yu
// & Harris (2005, Comput. Geotech. 32: 340-357): a rolling spring k_r whose moment is limited by
// |M| <= mu_r F_n r̄ (r̄ the contact's mean radius), so that contacts resist the free rolling of
// round discs that makes 2D disc packings too weak. No moment without compression.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class RollingFriction final : public Effect {
 public:
  RollingFriction()
      : Effect("rolling_friction",
               "contacts without bond resist rolling with a spring k_r up to |M| <= mu_r F_n r_mean "
               "(Jiang, Yu & Harris 2005)") {
    k_r_ = parameter({"k_r", "N*m/rad", 0.0, 1e7, 0.0, 5e2, "rolling stiffness of a contact without bond"});
    mu_r_ = parameter({"mu_r", "", 0.0, 1.0, 0.0, 0.05, "rolling friction coefficient"});
    acts_on(TestType::torsion, CurveBranch::residual);
    acts_on(TestType::shear_torsion, CurveBranch::residual);
    uses_rotation_direction();
  }

  double rolling_stiffness(const Rolling& at, const Own& own) const override {
    return at.bonded ? 0.0 : own.values[k_r_];
  }
  double rolling_limit(const Rolling& at, const Own& own) const override {
    return at.f_n > 0.0 ? own.values[mu_r_] * at.f_n * at.mean_radius : 0.0;
  }

 private:
  ParameterSlot k_r_, mu_r_;
};
}  // namespace
std::unique_ptr<const Effect> rolling_friction() { return make_effect<RollingFriction>(); }
}  // namespace bondlab::contactlaw::builtin
