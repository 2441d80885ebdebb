// A cohesive zone: the tensile force falls to zero over an opening delta_t after the peak instead
// of vanishing at once (quasi-brittle fracture of the cement layer).
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class TensionSoftening final : public Effect {
 public:
  std::string_view name() const override { return "tension_softening"; }
  std::string_view description() const override {
    return "after the tensile peak the force falls linearly to zero over an opening delta_t (cohesive-zone "
           "fracture of the cement)";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"delta_t", "m", 0.0, 1e-3, 0.0, 1e-5, "opening over which the tensile force vanishes"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::tension, "post_peak"}}; }
  double post_break_tension(double tension, double opening, const BondParameters& p,
                            EffectValues v) const override {
    if (v[0] <= 0.0 || opening >= v[0]) return tension;
    return std::fmax(tension, p.R_tb * (1.0 - opening / v[0]));
  }
};
}  // namespace
std::unique_ptr<const Effect> tension_softening() { return std::make_unique<TensionSoftening>(); }
}  // namespace bondlab::contactlaw::builtin
