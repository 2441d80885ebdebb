#pragma once
// Every number taken from the paper, in SI, in one place. Symbols follow the paper.
// Source: "A simple distinct element modeling of the mechanical behavior of methane
// hydrate-bearing sediments in deep seabed" — Section 2 (rod tests), Section 3.1 (Eq. 1, Eq. 2),
// Section 3.2 and Table 1 (DEM).

#include <array>
#include <limits>

namespace bondlab::paper {

// ---- Section 2: tests on two glued aluminium rods (12 mm diameter, 50 mm long, bond 3 mm wide)
inline constexpr double rod_k_t = 8.0e7;   // k_t, tensile stiffness [N/m]
inline constexpr double rod_R_t = 2.1e3;   // R_t, peak tensile strength [N]
inline constexpr double rod_k_c = 2.1e8;   // k_c, compressive stiffness [N/m]
inline constexpr double rod_R_c = 64.0e3;  // R_c, peak compressive strength [N]
inline constexpr double rod_k_s = 6.0e7;   // k_s, initial shear stiffness [N/m]
// Normal forces held during the shear tests (Fig. 7) [N]
inline constexpr std::array<double, 5> rod_shear_normal_forces{0.0, 2.0e3, 4.0e3, 6.0e3, 8.0e3};
inline constexpr double rod_loading_rate = 0.1e-3 / 60.0;  // 0.1 mm/min [m/s]
inline constexpr double rod_radius = 6.0e-3;  // the rods' radius (50 mm long, 12 mm diameter) [m]

// ---- Eq. 1: strength envelope fitted to the rod tests
inline constexpr double eq1_R_s0 = 3.5e3;   // R_s0, peak shear strength at F_n = 0 [N]
inline constexpr double eq1_R_tb = 2.1e3;   // R_tb, tensile strength [N]
inline constexpr double eq1_R_cb = 64.0e3;  // R_cb, compressive strength [N]
inline constexpr double eq1_mu = 0.2;       // μ, friction coefficient between the rods
inline constexpr double eq1_m = 1.0;        // m, fitting parameter
inline constexpr double eq1_n = 0.216;      // n, fitting parameter

// ---- Eq. 2: the DEM form of the envelope
inline constexpr double eq2_R_s0_over_R_tb = 1.66;  // R_s0 = 1.66 R_tb
inline constexpr double eq2_m = 1.0;
inline constexpr double eq2_n = 0.216;
inline constexpr double dem_mu = 0.5;  // μ, inter-grain friction coefficient (Section 3.2)

// ---- Table 1 and Section 3.2: DEM contact stiffnesses and sample
inline constexpr double dem_k_n = 1.5e8;  // normal stiffness, tension and compression [N/m]
inline constexpr double dem_k_s = 1.0e8;  // shear stiffness [N/m]
inline constexpr double dem_R_cb = std::numeric_limits<double>::infinity();  // "no failure"
inline constexpr std::array<double, 3> dem_R_tb_values{0.0, 1.0e3, 2.0e3};   // R_tb [N]
inline constexpr double dem_wall_mu = 0.0;                                   // walls rigid and frictionless
inline constexpr double dem_sample_width = 0.400;                            // [m]
inline constexpr double dem_sample_height = 0.700;                           // [m]
inline constexpr int dem_disc_count = 5000;
inline constexpr int dem_size_classes = 10;
inline constexpr double dem_d_min = 6.0e-3;    // [m]
inline constexpr double dem_d_max = 9.0e-3;    // [m]
inline constexpr double dem_d50 = 7.6e-3;      // [m]
inline constexpr double dem_C_u = 1.3;         // C_u = d60 / d10
inline constexpr double dem_density = 2650.0;  // ρ [kg/m³]
inline constexpr double dem_planar_void_ratio = 0.28;
inline constexpr double dem_preparation_pressure = 12.5e3;                     // 1D compression [Pa]
inline constexpr std::array<double, 3> dem_sigma3_values{50e3, 100e3, 200e3};  // σ3 [Pa]
inline constexpr double dem_axial_strain_rate = 0.001 / 60.0;                  // 0.1 %/min [1/s]

}  // namespace bondlab::paper
