// Paper, Section 3.1: for -R_tb < F_n <= 0 "due to the lack of the experimental data, it is
// assumed that ... the peak shear strength is equal to R_s0". A tensile normal force already
// loads the cement, so the shear peak should fall towards zero as F_n approaches -R_tb.
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class TensileShearWeakening final : public Effect {
 public:
  std::string_view name() const override { return "tensile_shear_weakening"; }
  std::string_view description() const override {
    return "under a tensile normal force the shear peak falls below R_s0, as R_s0 (1 + F_n / R_tb)^alpha "
           "(tension and shear share the cement's strength)";
  }
  std::vector<EffectParameter> parameters() const override {
    return {{"alpha", "", 0.0, 3.0, 0.0, 0.5, "exponent of the peak's fall towards F_n = -R_tb"}};
  }
  std::vector<CurveBranch> acts_on() const override { return {{TestType::shear, "peak"}}; }
  double peak_shear(double r_sb, double f_n, const BondParameters& p, EffectValues v) const override {
    if (f_n >= 0.0 || p.R_tb <= 0.0 || f_n <= -p.R_tb || v[0] <= 0.0) return r_sb;
    return r_sb * std::pow(1.0 + f_n / p.R_tb, v[0]);
  }
};
}  // namespace
std::unique_ptr<const Effect> tensile_shear_weakening() { return std::make_unique<TensileShearWeakening>(); }
}  // namespace bondlab::contactlaw::builtin
