// Paper, Section 2 ("failure criteria"): in the authors' complete bond model "both the peak shear
// force and the peak rolling resistance increase parabolically at first, and then increase linearly
// with the increasing of normal force. The peak shear force-peak rolling resistance strength envelope
// is in an elliptical shape." The simple law of the paper leaves the rolling direction out; this
// effect adds it to an intact bond: a rolling spring k_r and a peak moment of Eq. 1's form,
//   M_b = M_b0                              -R_tb < F_n <= 0
//   M_b = M_b0 (1 + m_r F_n / R_tb)^n_r     0 < F_n
// (at least the rolling limit of the bare contact, when rolling_friction gives one: the cement never
// makes a contact weaker in rolling than the friction it leaves behind), and the bond fails where
// (F_s / R_sb)² + (M / M_b)² > 1. After the break the contact rolls as a contact without bond
// (rolling_friction, or freely).
#include <cmath>

#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {
class BondRolling final : public Effect {
 public:
  BondRolling()
      : Effect("bond_rolling",
               "an intact bond resists relative rotation with a rolling spring k_r up to a peak moment "
               "M_b0 (1 + m_r F_n/R_tb)^n_r; it fails on the ellipse (F_s/R_sb)^2 + (M/M_b)^2 = 1") {
    k_r_ = parameter({"k_r", "N*m/rad", 0.0, 1e7, 0.0, 2e3, "rolling stiffness of the intact bond"});
    m_b0_ = parameter({"M_b0", "N*m", 1e-6, 1e5, 5.0, 5.0, "peak moment of the bond at F_n = 0"});
    m_r_ = parameter({"m_r", "", 0.0, 20.0, 1.0, 1.0, "growth of the peak moment with F_n/R_tb"});
    n_r_ = parameter({"n_r", "", 0.0, 2.0, 0.216, 0.216, "exponent of the peak moment's growth"});
    acts_on(TestType::torsion, CurveBranch::pre_peak);
    acts_on(TestType::torsion, CurveBranch::peak);
    acts_on(TestType::shear_torsion, CurveBranch::peak);
    uses_rotation_direction();
  }

  double rolling_stiffness(const Rolling& at, const Own& own) const override {
    return at.bonded ? own.values[k_r_] : 0.0;
  }
  double peak_moment(const Rolling& at, const Own& own) const override {
    const double m_b0 = own.values[m_b0_];
    const auto& p = at.law;
    if (p.R_tb <= 0.0) return 0.0;
    if (at.f_n <= -p.R_tb) return 0.0;
    if (at.f_n <= 0.0) return m_b0;
    return m_b0 * std::pow(1.0 + own.values[m_r_] * at.f_n / p.R_tb, own.values[n_r_]);
  }
  // M_b0 wherever the bond holds: m_r, n_r >= 0 make the growth factor at least 1 in compression,
  // and a pow of at least 1 to a power of at least 0 rounds to at least 1.
  double peak_moment_floor(const Rolling& at, const Own& own) const override {
    const auto& p = at.law;
    if (p.R_tb <= 0.0 || at.f_n <= -p.R_tb) return 0.0;
    return own.values[m_b0_];
  }

 private:
  ParameterSlot k_r_, m_b0_, m_r_, n_r_;
};
}  // namespace
std::unique_ptr<const Effect> bond_rolling() { return make_effect<BondRolling>(); }
}  // namespace bondlab::contactlaw::builtin
