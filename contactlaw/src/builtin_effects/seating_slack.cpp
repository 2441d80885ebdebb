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
  SeatingSlack()
      : Effect(
            "seating_slack",
            "every test starts with a slack u0 that the rig takes up before the bond carries load (seating, "
            "play in the grips)") {
    u0_ = parameter({"u0", "m", 0.0, 2e-4, 0.0, 5e-6, "displacement taken up before the elastic branch"});
    acts_on(TestType::shear, CurveBranch::pre_peak);
    acts_on(TestType::tension, CurveBranch::pre_peak);
    acts_on(TestType::compression, CurveBranch::elastic);
  }
  double elastic_normal(const ElasticNormal& at, const Own& own) const override {
    return take_up(at.force, at.u_n, own.values[u0_]);
  }
  double elastic_shear(const ElasticShear& at, const Own& own) const override {
    return take_up(at.force, at.u_e, own.values[u0_]);
  }

 private:
  ParameterSlot u0_;
};
}  // namespace
std::unique_ptr<const Effect> seating_slack() { return make_effect<SeatingSlack>(); }
}  // namespace bondlab::contactlaw::builtin
