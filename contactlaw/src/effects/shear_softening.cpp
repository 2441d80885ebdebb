// Paper, Section 2 / Fig. 7: "after the peak ... it decreases to the residual shear strength
// linearly after the cementation experiences a strain softening stage when F_n is larger than
// zero"; at F_n = 0 the drop stays abrupt.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class ShearSoftening final : public Effect {
 public:
  std::string_view name() const override { return "shear_softening"; }
  std::string_view description() const override {
    return "after the shear peak under F_n > 0 the force falls linearly to the residual over a slip "
           "delta_soft "
           "instead of dropping at once (progressive debonding of the cement)";
  }
  std::vector<EffectParameter> parameters() const override {
    return {
        {"delta_soft", "m", 0.0, 2e-3, 0.0, 3e-5, "slip over which the force softens from peak to residual"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::shear, "post_peak"}}; }
  double post_peak_shear(double limit, double peak, double residual, double slip, double f_n,
                         const BondParameters&, EffectValues v) const override {
    const double delta = v[0];
    if (delta <= 0.0 || f_n <= 0.0 || slip >= delta) return limit;
    return std::fmax(limit, peak - (peak - residual) * slip / delta);
  }
};
}  // namespace
std::unique_ptr<const Effect> shear_softening() { return std::make_unique<ShearSoftening>(); }
}  // namespace bondlab::contactlaw::builtin
