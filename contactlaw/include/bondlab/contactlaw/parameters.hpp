#pragma once
// Parameters of the bond contact law (paper Section 3.1, Eq. 1 and Eq. 2). Plain value type:
// the same object serves the rod tests, the fitter and the DEM.

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace bondlab::contactlaw {

struct BondParameters {
  double k_t = 0.0;   // k_t, normal stiffness in tension [N/m]
  double k_c = 0.0;   // k_c, normal stiffness in compression [N/m]
  double k_s = 0.0;   // k_s, shear stiffness [N/m]
  double R_tb = 0.0;  // R_tb, tensile strength [N]; 0 means "no bond" (frictional contact)
  double R_cb = std::numeric_limits<double>::infinity();  // R_cb, crushing strength [N]; inf = never
  double R_s0 = 0.0;                                      // R_s0, peak shear strength at F_n = 0 [N]
  double m = 1.0;                                         // m, envelope fitting parameter [-]
  double n = 1.0;                                         // n, envelope exponent [-], 0 <= n <= 1
  double mu = 0.0;  // μ, Coulomb friction coefficient (residual and broken contacts) [-]

  friend bool operator==(const BondParameters&, const BondParameters&) = default;
};

// The parameter names used in files, reports and command lines, in a fixed order.
inline constexpr std::array<std::string_view, 9> kParameterNames{"k_t",  "k_c", "k_s", "R_tb", "R_cb",
                                                                 "R_s0", "m",   "n",   "mu"};
// SI unit of each named parameter ("" for dimensionless).
[[nodiscard]] std::string_view parameter_unit(std::string_view name);
// Access by name; nullptr/throws std::out_of_range for an unknown name.
[[nodiscard]] double get_parameter(const BondParameters& p, std::string_view name);
void set_parameter(BondParameters& p, std::string_view name, double value);

// Empty if the parameters describe a usable law, else a sentence saying what is wrong.
[[nodiscard]] std::optional<std::string> check(const BondParameters& p);
// Throws std::invalid_argument with the sentence from check().
void validate(const BondParameters& p);

// Eq. 1 with the rod values (Section 2 stiffnesses; R_s0 3.5 kN, R_tb 2.1 kN, R_cb 64 kN, μ 0.2,
// m 1.0, n 0.216).
[[nodiscard]] BondParameters paper_rod();
// Table 1 + Eq. 2: k_t = k_c = 1.5e8 N/m, k_s = 1.0e8 N/m, R_s0 = 1.66 R_tb, m = 1, n = 0.216,
// no compressive failure, μ = 0.5. R_tb = 0 gives an unbonded, purely frictional contact.
[[nodiscard]] BondParameters paper_dem(double R_tb);
// The Eq. 2 form applied to any parameter set: R_s0 = ratio·R_tb, m, n as in Eq. 2.
[[nodiscard]] BondParameters with_eq2_envelope(BondParameters p, double R_s0_over_R_tb = 1.66);

}  // namespace bondlab::contactlaw
