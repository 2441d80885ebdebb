// A cohesive zone: the tensile force falls to zero over an opening delta_t after the peak instead
// of vanishing at once (quasi-brittle fracture of the cement layer).
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class TensionSoftening final : public Effect {
 public:
  TensionSoftening()
      : Effect(
            "tension_softening",
            "after the tensile peak the force falls linearly to zero over an opening delta_t (cohesive-zone "
            "fracture of the cement)") {
    delta_ =
        parameter({"delta_t", "m", 0.0, 1e-3, 0.0, 1e-5, "opening over which the tensile force vanishes"});
    acts_on(TestType::tension, CurveBranch::post_peak);
  }
  double post_break_tension(const PostBreakTension& at, const Own& own) const override {
    const double delta = own.values[delta_];
    if (delta <= 0.0 || at.opening >= delta) return at.tension;
    return std::fmax(at.tension, at.law.R_tb * (1.0 - at.opening / delta));
  }

 private:
  ParameterSlot delta_;
};
}  // namespace
std::unique_ptr<const Effect> tension_softening() { return make_effect<TensionSoftening>(); }
}  // namespace bondlab::contactlaw::builtin
