// Paper, Section 2 and Conclusion (1): "approximate linear elasticity dominates the pre-failure
// stage ... although a global non-linearity is often observed". A quadratic loss of tangent
// stiffness towards the strength: F = F_lin (1 - beta |F_lin| / R), R the branch's strength.
// beta < 0.25 keeps the curve rising until it reaches R.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
double soften(double f_linear, double strength, double beta) {
  if (beta <= 0.0 || !(strength > 0.0) || !std::isfinite(strength)) return f_linear;
  return f_linear * (1.0 - beta * std::fabs(f_linear) / strength);
}

class PrepeakNonlinearity final : public Effect {
 public:
  std::string_view name() const override { return "prepeak_nonlinearity"; }
  std::string_view description() const override {
    return "the elastic branches bend over before the peak: the tangent stiffness falls as the force "
           "approaches "
           "the strength (micro-cracking of the cement)";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"beta_s", "", 0.0, 0.24, 0.0, 0.1, "curvature of the pre-peak shear branch"},
            {"beta_n", "", 0.0, 0.24, 0.0, 0.1, "curvature of the tension and compression branches"}};
  }
  std::vector<CurveBranch> acts_on() const override {
    return {
        {TestType::shear, "pre_peak"}, {TestType::tension, "pre_peak"}, {TestType::compression, "elastic"}};
  }
  double elastic_shear(double f_linear, double, double, double peak, const BondParameters&,
                       EffectValues v) const override {
    return soften(f_linear, peak, v[0]);
  }
  double elastic_normal(double f_linear, double, const BondParameters& p, EffectValues v) const override {
    return soften(f_linear, f_linear < 0.0 ? p.R_tb : p.R_cb, v[1]);
  }
};
}  // namespace
std::unique_ptr<const Effect> prepeak_nonlinearity() { return std::make_unique<PrepeakNonlinearity>(); }
}  // namespace bondlab::contactlaw::builtin
