// Paper, Section 2 / Fig. 6: after the epoxy is crushed "the compressive stiffness decreases
// significantly. However, as the epoxy resin is subsequently squeezed out, the compressive
// stiffness increases up to a constant value again".
#include <algorithm>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class CrushRestiffening final : public Effect {
 public:
  CrushRestiffening()
      : Effect("crush_restiffening",
               "after crushing, the compressive stiffness drops by a fraction 'drop' over a closure delta_r "
               "while the crushed cement is squeezed out, then recovers k_c") {
    drop_ = parameter({"drop", "", 0.0, 0.95, 0.0, 0.6, "fractional loss of k_c just after crushing"});
    delta_ =
        parameter({"delta_r", "m", 0.0, 3e-3, 0.0, 1e-4, "closure after crushing until k_c is recovered"});
    acts_on(TestType::compression, CurveBranch::post_crush);
  }
  double post_crush_normal(const PostCrushNormal& at, const Own& own) const override {
    return at.force - own.values[drop_] * at.law.k_c * std::clamp(at.closure, 0.0, own.values[delta_]);
  }

 private:
  ParameterSlot drop_, delta_;
};
}  // namespace
std::unique_ptr<const Effect> crush_restiffening() { return make_effect<CrushRestiffening>(); }
}  // namespace bondlab::contactlaw::builtin
