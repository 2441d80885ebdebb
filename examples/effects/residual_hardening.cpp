// An effect of your own, as docs/effects.md builds it step by step: after the bond breaks in shear,
// the residual force keeps rising with slip — broken cement and asperities interlock and ride up
// on each other against the held normal force. None of the built-in effects can make a residual
// plateau rise. Copy this file into effects/, rebuild, and `bondlab diagnose` considers it.
#include <bondlab/contactlaw/effect_registry.hpp>

namespace {

using namespace bondlab::contactlaw;

class ResidualHardening final : public Effect {
 public:
  ResidualHardening()
      : Effect("residual_hardening",
               "the residual shear force rises with slip, mu F_n (1 + h slip / 1 mm), as broken cement "
               "interlocks") {
    // name, unit, lower, upper, zero (gives back the base law), typical (a visible amount), meaning
    h_ = parameter({"h", "", 0.0, 20.0, 0.0, 2.0, "relative rise of the residual per millimetre of slip"});
    acts_on(TestType::shear, CurveBranch::residual);
  }

  // The one hook this effect needs: the residual strength after `slip` metres of sliding.
  double residual_shear(const ResidualShear& at, const Own& own) const override {
    return at.strength * (1.0 + own.values[h_] * at.slip / 1e-3);
  }

 private:
  ParameterSlot h_;
};

const bool registered = register_effect<ResidualHardening>();

}  // namespace
