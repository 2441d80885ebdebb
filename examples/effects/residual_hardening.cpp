// An effect of your own, as docs/effects.md builds it step by step: after the bond breaks in shear,
// the residual force keeps rising with slip — broken cement and asperities interlock and ride up
// on each other against the held normal force. None of the built-in effects can make a residual
// plateau rise. Copy this file into effects/, rebuild, and `bondlab diagnose` considers it.
#include <bondlab/contactlaw/effect_registry.hpp>

namespace {

using namespace bondlab::contactlaw;

class ResidualHardening final : public Effect {
 public:
  std::string_view name() const override { return "residual_hardening"; }
  std::string_view description() const override {
    return "the residual shear force rises with slip, mu F_n (1 + h slip / 1 mm), as broken cement "
           "interlocks";
  }
  std::vector<EffectParameter> parameters() const override {
    // name, unit, lower, upper, zero (gives back the base law), typical (a visible amount), meaning
    return {{"h", "", 0.0, 20.0, 0.0, 2.0, "relative rise of the residual per millimetre of slip"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::shear, "residual"}}; }

  // The one hook this effect needs: the residual strength after `slip` metres of sliding.
  double residual_shear(double r_sbr, double, double slip, const BondParameters&,
                        EffectValues v) const override {
    return r_sbr * (1.0 + v[0] * slip / 1e-3);
  }
};

const bool registered = register_effect<ResidualHardening>();

}  // namespace
