// The paper finds k_s "almost the same" at every F_n; a contact whose cement is confined by the
// normal force usually stiffens in shear (Hertz-like contact area growth under compression).
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class NormalStiffening final : public Effect {
 public:
  NormalStiffening()
      : Effect(
            "normal_stiffening",
            "the shear stiffness grows with the compressive normal force, k_s (1 + gamma F_n / R_tb), as the "
            "confined contact area grows") {
    gamma_ = parameter({"gamma", "", -0.2, 3.0, 0.0, 0.1, "relative growth of k_s per R_tb of normal force"});
    acts_on(TestType::shear, CurveBranch::pre_peak);
  }
  double elastic_shear(const ElasticShear& at, const Own& own) const override {
    if (at.f_n <= 0.0 || at.law.R_tb <= 0.0) return at.force;
    return at.force * std::fmax(1.0 + own.values[gamma_] * at.f_n / at.law.R_tb, 0.05);
  }

 private:
  ParameterSlot gamma_;
};
}  // namespace
std::unique_ptr<const Effect> normal_stiffening() { return make_effect<NormalStiffening>(); }
}  // namespace bondlab::contactlaw::builtin
