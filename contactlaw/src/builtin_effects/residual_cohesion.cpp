// Broken cement leaves debris and interlocked asperities behind: the residual plateau sits above
// the Coulomb line μF_n by a constant, the residual cohesion.
#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class ResidualCohesion final : public Effect {
 public:
  ResidualCohesion()
      : Effect("residual_cohesion",
               "after the break the contact keeps a residual cohesion c_r above the Coulomb friction mu F_n "
               "(cement debris, interlocking)") {
    c_r_ = parameter({"c_r", "N", 0.0, 5e3, 0.0, 200.0, "residual cohesion under compression"});
    acts_on(TestType::shear, CurveBranch::residual);
  }
  double residual_shear(const ResidualShear& at, const Own& own) const override {
    return at.f_n > 0.0 ? at.strength + own.values[c_r_] : at.strength;
  }

 private:
  ParameterSlot c_r_;
};
}  // namespace
std::unique_ptr<const Effect> residual_cohesion() { return make_effect<ResidualCohesion>(); }
}  // namespace bondlab::contactlaw::builtin
