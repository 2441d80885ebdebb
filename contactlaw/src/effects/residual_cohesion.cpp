// Broken cement leaves debris and interlocked asperities behind: the residual plateau sits above
// the Coulomb line μF_n by a constant, the residual cohesion.
#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class ResidualCohesion final : public Effect {
 public:
  std::string_view name() const override { return "residual_cohesion"; }
  std::string_view description() const override {
    return "after the break the contact keeps a residual cohesion c_r above the Coulomb friction mu F_n "
           "(cement debris, interlocking)";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"c_r", "N", 0.0, 5e3, 0.0, 200.0, "residual cohesion under compression"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::shear, "residual"}}; }
  double residual_shear(double r_sbr, double f_n, double, const BondParameters&,
                        EffectValues v) const override {
    return f_n > 0.0 ? r_sbr + v[0] : r_sbr;
  }
};
}  // namespace
std::unique_ptr<const Effect> residual_cohesion() { return std::make_unique<ResidualCohesion>(); }
}  // namespace bondlab::contactlaw::builtin
