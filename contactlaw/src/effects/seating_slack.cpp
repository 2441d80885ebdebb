// Test rigs take up play before the specimen carries load: a toe at the start of every measured
// curve, i.e. a displacement u0 before the elastic branch begins.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
double take_up(double f_linear, double u, double u0) {
  if (u0 <= 0.0 || u == 0.0) return f_linear;
  return f_linear * std::fmax(std::fabs(u) - u0, 0.0) / std::fabs(u);
}

class SeatingSlack final : public Effect {
 public:
  std::string_view name() const override { return "seating_slack"; }
  std::string_view description() const override {
    return "every test starts with a slack u0 that the rig takes up before the bond carries load (seating, "
           "play "
           "in the grips)";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"u0", "m", 0.0, 2e-4, 0.0, 5e-6, "displacement taken up before the elastic branch"}};
  }
  std::vector<CurveBranch> acts_on() const override {
    return {
        {TestType::shear, "pre_peak"}, {TestType::tension, "pre_peak"}, {TestType::compression, "elastic"}};
  }
  double elastic_normal(double f_linear, double u_n, const BondParameters&, EffectValues v) const override {
    return take_up(f_linear, u_n, v[0]);
  }
  double elastic_shear(double f_linear, double u_e, double, double, const BondParameters&,
                       EffectValues v) const override {
    return take_up(f_linear, u_e, v[0]);
  }
};
}  // namespace
std::unique_ptr<const Effect> seating_slack() { return std::make_unique<SeatingSlack>(); }
}  // namespace bondlab::contactlaw::builtin
