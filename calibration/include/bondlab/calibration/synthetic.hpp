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
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

// One specimen whose strengths (R_tb, R_cb, R_s0) are `strength_factor` times what its scatter
// draw gives: a defective specimen (a flawed cement layer, a misaligned rod) among sound twins.
struct DefectiveSpecimen {
  std::string test_id;  // e.g. "S4kN-b"
  double strength_factor = 0.5;
};

// A peak shear envelope outside Eq. 1: it rises with F_n to `peak_at_max` at `normal_force_at_max`
// and falls again, symmetrically (a parabola in F_n), as thick bonds do (Jiang et al. 2012). For
// F_n <= 0 the peak is the law's R_s0. Each specimen keeps its strength scatter: its R_s0 is set so
// that the base law's peak at the test's F_n equals the parabola's, times the specimen's draw.
struct RisingFallingEnvelope {
  double normal_force_at_max = 4000.0;  // [N]
  double peak_at_max = 4400.0;          // [N]
  [[nodiscard]] double peak(double R_s0, double f_n) const;
};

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
  // Rotation tests besides the suite [N]: at each of these normal forces a torsion test and a
  // shear_torsion test (slip and rotation in proportion, so that the bond fails on the ellipse with
  // both halves loaded alike), `replicates` times each, by rodtest's path driver. Each specimen's
  // k_r and M_b0 (of bond_rolling, when the effects hold it) scatter as its stiffnesses and strengths;
  // the moment gets noise σ_abs·r + σ_rel·max|M| (r the rod radius: the force noise at its lever).
  std::vector<double> torsion_normal_forces;
  // Lab-like departures from the base law (see lab_like_options).
  std::optional<DefectiveSpecimen> defect;
  std::optional<RisingFallingEnvelope> envelope;
};

// Presets for the lab-like datasets that calibration and diagnosis must hold on (`bondlab synth
// --kind KIND`); each starts from the paper's law and suite:
//   defective-specimen       1 % scatter, noise 15 N + 0.5 %, 2 replicates; S4kN-b at half strength
//   defective-single         4 % strength scatter, 1 specimen per condition; one shear test, drawn from the
//                            seed, at half strength
//   defective-pair           the same with 2 specimens per condition
//   rising-falling-envelope  2 % scatter, noise 15 N + 0.5 %; peak envelope up to 4.4 kN at 4 kN, back to
//                            R_s0 at 8 kN
//   prepeak-scatter          prepeak_nonlinearity (typical), 5 % stiffness and strength scatter, 3 replicates
//   three-effects            shear_softening + crush_restiffening + residual_cohesion (c_r = 350 N)
//   four-effects             the same + prepeak_nonlinearity (typical)
//   specimen-scatter         4 % strength scatter, 1 % stiffness scatter, 2 replicates, noise 15 N + 0.5 %
//   shear-torsion            bond_rolling (typical), the suite plus torsion and shear_torsion tests at
//                            F_n = 0, 2, 4, 8 kN; 1 % scatter, noise 15 N + 0.5 %, 2 replicates
// The effects are looked up in contactlaw's registry. Throws std::invalid_argument for another kind.
// make_base_dataset throws std::invalid_argument when the defect names a test the suite lacks (say,
// after the shear normal forces were changed).
inline constexpr std::string_view kLabLikeKinds[] = {
    "defective-specimen", "defective-single", "defective-pair", "rising-falling-envelope",
    "prepeak-scatter",    "three-effects",    "four-effects",   "specimen-scatter",
    "shear-torsion"};
[[nodiscard]] SyntheticOptions lab_like_options(std::string_view kind, std::uint64_t seed = 1);

[[nodiscard]] Dataset make_base_dataset(const SyntheticOptions& options);
[[nodiscard]] Dataset make_paper_like_dataset(const SyntheticOptions& options);

// Writes a dataset in the rod CSV contract with a `specimen` column (atomically):
//   test_id,test_type,normal_force_N,displacement_m,force_N,specimen
// and, when it holds rotation tests, their columns (one row per sample of each test, its views joined;
// 0 in them for the other tests):
//   test_id,test_type,normal_force_N,displacement_m,force_N,rotation_rad,moment_Nm,specimen
void write_dataset_csv(const std::filesystem::path& path, const Dataset& dataset);

}  // namespace bondlab::calibration
