// Paper, Section 2 / Fig. 6: after the epoxy is crushed "the compressive stiffness decreases
// significantly. However, as the epoxy resin is subsequently squeezed out, the compressive
// stiffness increases up to a constant value again".
#include <algorithm>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class CrushRestiffening final : public Effect {
 public:
  std::string_view name() const override { return "crush_restiffening"; }
  std::string_view description() const override {
    return "after crushing, the compressive stiffness drops by a fraction 'drop' over a closure delta_r "
           "while the "
           "crushed cement is squeezed out, then recovers k_c";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"drop", "", 0.0, 0.95, 0.0, 0.6, "fractional loss of k_c just after crushing"},
            {"delta_r", "m", 0.0, 3e-3, 0.0, 1e-4, "closure after crushing until k_c is recovered"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::compression, "post_crush"}}; }
  double post_crush_normal(double f_linear, double closure, const BondParameters& p,
                           EffectValues v) const override {
    return f_linear - v[0] * p.k_c * std::clamp(closure, 0.0, v[1]);
  }
};
}  // namespace
std::unique_ptr<const Effect> crush_restiffening() { return std::make_unique<CrushRestiffening>(); }
}  // namespace bondlab::contactlaw::builtin
