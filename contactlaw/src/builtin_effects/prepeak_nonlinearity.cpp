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
  PrepeakNonlinearity()
      : Effect("prepeak_nonlinearity",
               "the elastic branches bend over before the peak: the tangent stiffness falls as the force "
               "approaches the strength (micro-cracking of the cement)") {
    beta_s_ = parameter({"beta_s", "", 0.0, 0.24, 0.0, 0.1, "curvature of the pre-peak shear branch"});
    beta_n_ =
        parameter({"beta_n", "", 0.0, 0.24, 0.0, 0.1, "curvature of the tension and compression branches"});
    acts_on(TestType::shear, CurveBranch::pre_peak);
    acts_on(TestType::tension, CurveBranch::pre_peak);
    acts_on(TestType::compression, CurveBranch::elastic);
  }
  double elastic_shear(const ElasticShear& at, const Own& own) const override {
    return soften(at.force, at.peak, own.values[beta_s_]);
  }
  double elastic_normal(const ElasticNormal& at, const Own& own) const override {
    return soften(at.force, at.force < 0.0 ? at.law.R_tb : at.law.R_cb, own.values[beta_n_]);
  }

 private:
  ParameterSlot beta_s_, beta_n_;
};
}  // namespace
std::unique_ptr<const Effect> prepeak_nonlinearity() { return make_effect<PrepeakNonlinearity>(); }
}  // namespace bondlab::contactlaw::builtin
