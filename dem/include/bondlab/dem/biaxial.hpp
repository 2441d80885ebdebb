#pragma once
// The drained biaxial protocol (paper Section 3.3, Fig. 13) on a prepared sample:
//  1. bonds at every disc-disc contact whose gap is <= preparation.bond_gap_tolerance·d_min
//     (the paper's step 3; R_tb = 0 leaves the sample unbonded);
//  2. consolidation: the four walls servo-controlled to σ3 until equilibrium (every wall within
//     equilibrium.stress_tolerance of σ3 and unbalanced-force ratio below its limit);
//  3. drained compression: top and bottom walls move towards each other at a constant axial
//     strain rate ε̇ (relative to the consolidated height H0) while the lateral walls are
//     servo-controlled at σ3, up to biaxial.max_axial_strain.
// Quasi-static by construction: ε̇ follows from the target inertial number I = ε̇·d50·√(ρ/σ3)
// (a time-scaled rate, as DEM practice does; the paper's 0.1 %/min is far slower), and a rate whose
// I exceeds biaxial.max_inertial_number is refused.
//
// Checkpoints (every biaxial.checkpoint_every steps) hold the complete engine and protocol state;
// a resumed run produces bit-identical results to an uninterrupted one. A signal (SIGTERM, SIGINT,
// SIGHUP; common/interrupt.hpp) stops the run after the step in progress: it writes a checkpoint
// there and throws bondlab::Interrupted.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/sample_file.hpp"

namespace bondlab::dem {

// One record of the test. While shearing, σ1 and σ3 are the wall stresses averaged over every step
// since the previous record (the instantaneous force of a few dozen wall contacts fluctuates with
// each rearrangement of the contact network, as a load cell's raw signal does), and the rates are
// measured from the walls' motion over that interval.
struct SeriesRow {
  std::int64_t step = 0;
  double time = 0, axial_strain = 0, volumetric_strain = 0;  // ε_v > 0: dilation
  double sigma1 = 0, sigma3 = 0, p = 0, q = 0;               // [Pa], p = (σ1+σ3)/2, q = (σ1−σ3)/2
  double void_ratio = 0, coordination = 0;
  std::int64_t bonds_intact = 0, bonds_broken_tension = 0, bonds_broken_shear = 0, bonds_crushed = 0;
  double kinetic_energy = 0, unbalanced_force_ratio = 0;
  // Measured inertial number I = γ̇·d50·√(ρ/p), γ̇ = ε̇_1 − ε̇_3 from the walls' motion over the
  // interval (compression positive), p the measured mean stress.
  double inertial_number = 0;
  // Root mean square of the discs' velocity about the walls' affine field [m/s], and that over
  // γ̇·d50 (the fluctuation relative to the mean shear, of order 1–10 in slow dense flow).
  double velocity_fluctuation = 0, fluctuation_ratio = 0;
  double sigma3_error = 0;  // (σ3 measured − σ3 target) / σ3 target
};

struct Snapshot {
  std::int64_t step = 0;
  double time = 0, axial_strain = 0;
  Particles particles;
  std::vector<ContactRecord> contacts;
  ContactHistoryLayout layout;  // what the contacts carry beyond the base law's state
};

struct BiaxialInfo {
  std::string law_origin;      // how the law was chosen (recorded in every output)
  std::string contact_kernel;  // which contact kernel the engine ran and why (Engine::contact_kernel)
  contactlaw::LawFile law;
  double sigma3 = 0, strain_rate = 0, inertial_number = 0, time_step = 0, critical_time_step = 0;
  double H0 = 0, W0 = 0, A0 = 0, solid_area = 0;
  std::int64_t bonds_formed = 0, consolidation_steps = 0, shear_start_step = 0;
  double bond_gap = 0;  // [m]
};

struct BiaxialResult {
  BiaxialInfo info;
  std::vector<SeriesRow> series;
  std::vector<Snapshot> snapshots;
  double wall_seconds = 0;
  std::int64_t particle_steps = 0;  // discs × steps computed in this process
};

struct BiaxialProgress {
  bool consolidating = true;
  double axial_strain = 0, target_strain = 0, q = 0, sigma3_error = 0;
  std::int64_t broken = 0, steps = 0;
};

struct BiaxialRun {
  Config config;            // the sample's config with the test's overrides (biaxial.*, dem.*)
  contactlaw::LawFile law;  // the test's law
  std::string law_origin;
  std::string sample_name;           // recorded, and checked on resume
  std::filesystem::path checkpoint;  // empty: no checkpoints
  bool resume = false;
  std::int64_t kill_at_step = -1;  // testing aid: raise kill_signal after this engine step
  int kill_signal = 9;             // SIGKILL: dies like a killed process; SIGTERM: stops with a checkpoint
  std::function<void(const BiaxialProgress&)> progress;
};

[[nodiscard]] BiaxialResult run_biaxial(const Sample& sample, const BiaxialRun& run);

// Peak of q over the series [Pa], and the axial strain at it.
[[nodiscard]] std::pair<double, double> peak_q(const std::vector<SeriesRow>& series);

}  // namespace bondlab::dem
