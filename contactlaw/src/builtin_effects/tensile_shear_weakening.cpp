// Paper, Section 3.1: for -R_tb < F_n <= 0 "due to the lack of the experimental data, it is
// assumed that ... the peak shear strength is equal to R_s0". A tensile normal force already
// loads the cement, so the shear peak should fall towards zero as F_n approaches -R_tb.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class TensileShearWeakening final : public Effect {
 public:
  TensileShearWeakening()
      : Effect("tensile_shear_weakening",
               "under a tensile normal force the shear peak falls below R_s0, as R_s0 (1 + F_n / R_tb)^alpha "
               "(tension and shear share the cement's strength)") {
    alpha_ = parameter({"alpha", "", 0.0, 3.0, 0.0, 0.5, "exponent of the peak's fall towards F_n = -R_tb"});
    acts_on(TestType::shear, CurveBranch::peak);
  }
  double peak_shear(const PeakShear& at, const Own& own) const override {
    const double alpha = own.values[alpha_];
    const auto& p = at.law;
    if (at.f_n >= 0.0 || p.R_tb <= 0.0 || at.f_n <= -p.R_tb || alpha <= 0.0) return at.strength;
    return at.strength * std::pow(1.0 + at.f_n / p.R_tb, alpha);
  }

 private:
  ParameterSlot alpha_;
};
}  // namespace
std::unique_ptr<const Effect> tensile_shear_weakening() { return make_effect<TensileShearWeakening>(); }
}  // namespace bondlab::contactlaw::builtin
