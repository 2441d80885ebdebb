// Paper, Section 2 / Fig. 7: "after the peak ... it decreases to the residual shear strength
// linearly after the cementation experiences a strain softening stage when F_n is larger than
// zero"; at F_n = 0 the drop stays abrupt.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class ShearSoftening final : public Effect {
 public:
  ShearSoftening()
      : Effect("shear_softening",
               "after the shear peak under F_n > 0 the force falls linearly to the residual over a slip "
               "delta_soft instead of dropping at once (progressive debonding of the cement)") {
    delta_ = parameter(
        {"delta_soft", "m", 0.0, 2e-3, 0.0, 3e-5, "slip over which the force softens from peak to residual"});
    acts_on(TestType::shear, CurveBranch::post_peak);
  }
  double post_peak_shear(const PostPeakShear& at, const Own& own) const override {
    const double delta = own.values[delta_];
    if (delta <= 0.0 || at.f_n <= 0.0 || at.slip >= delta) return at.limit;
    return std::fmax(at.limit, at.peak - (at.peak - at.residual) * at.slip / delta);
  }

 private:
  ParameterSlot delta_;
};
}  // namespace
std::unique_ptr<const Effect> shear_softening() { return make_effect<ShearSoftening>(); }
}  // namespace bondlab::contactlaw::builtin
