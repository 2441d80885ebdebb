#pragma once
// Synthetic rod datasets, for recovery tests and demonstrations. Both are plainly synthetic: the
// paper's measured curves are not public.
//
// (a) "base": made by the base law itself (contactlaw::run_rod_test, which records the sample at
//     the failure instant, as a logger triggered by the drop would) with the paper's suite: tension,
//     compression and shear at F_n = 0, 2, 4, 6, 8 kN, each `replicates` times. Noise model, seeded:
//       - replicate scatter: each specimen's stiffnesses are multiplied by (1 + s_k z) and its
//         strengths R_tb, R_cb, R_s0 by (1 + s_R z), z ~ N(0, 1) independent per specimen and
//         parameter; m, n, μ are material constants and not scattered;
//       - measurement noise: each force sample gets N(0, σ²), σ = σ_abs + σ_rel · max|F| of the
//         nominal test curve, independent between samples;
//       - displacements are exact (the loading frame is displacement-controlled).
// (b) "paper-like": curves with what the paper describes and its simple law neglects — a short
//     softening stage after the shear peak when F_n > 0, a stiffness drop after crushing and
//     re-stiffening as the contact area grows, and a slight global non-linearity before the peaks —
//     on the same grid and with the same noise model.

#include <cstdint>
#include <filesystem>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

struct SyntheticOptions {
  contactlaw::BondParameters law = contactlaw::paper_rod();
  int samples_per_test = 500;       // increments per test
  int replicates = 2;               // specimens per test condition
  double noise_absolute = 5.0;      // σ_abs [N]
  double noise_relative = 0.004;    // σ_rel [-]
  double stiffness_scatter = 0.01;  // s_k [-]
  double strength_scatter = 0.01;   // s_R [-]
  std::uint64_t seed = 1;
  // Noise-free: no scatter, no noise (the options above are ignored).
  bool noise_free = false;
  // Effects the base dataset is made with (contactlaw::ExtendedLaw); empty: the base law. This is how
  // the diagnosis tests make data that carry a known missing effect.
  std::vector<contactlaw::ActiveEffect> effects;
  // Normal forces of the shear tests [N]; empty: the paper's 0, 2, 4, 6, 8 kN. Negative values are
  // shear under a held tension.
  std::vector<double> shear_normal_forces;
};

[[nodiscard]] Dataset make_base_dataset(const SyntheticOptions& options);
[[nodiscard]] Dataset make_paper_like_dataset(const SyntheticOptions& options);

// Writes a dataset in the rod CSV contract with a `specimen` column (atomically):
//   test_id,test_type,normal_force_N,displacement_m,force_N,specimen
void write_dataset_csv(const std::filesystem::path& path, const Dataset& dataset);

}  // namespace bondlab::calibration
