// The paper finds k_s "almost the same" at every F_n; a contact whose cement is confined by the
// normal force usually stiffens in shear (Hertz-like contact area growth under compression).
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class NormalStiffening final : public Effect {
 public:
  std::string_view name() const override { return "normal_stiffening"; }
  std::string_view description() const override {
    return "the shear stiffness grows with the compressive normal force, k_s (1 + gamma F_n / R_tb), as the "
           "confined contact area grows";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"gamma", "", -0.2, 3.0, 0.0, 0.1, "relative growth of k_s per R_tb of normal force"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::shear, "pre_peak"}}; }
  double elastic_shear(double f_linear, double, double f_n, double, const BondParameters& p,
                       EffectValues v) const override {
    if (f_n <= 0.0 || p.R_tb <= 0.0) return f_linear;
    return f_linear * std::fmax(1.0 + v[0] * f_n / p.R_tb, 0.05);
  }
};
}  // namespace
std::unique_ptr<const Effect> normal_stiffening() { return std::make_unique<NormalStiffening>(); }
}  // namespace bondlab::contactlaw::builtin
