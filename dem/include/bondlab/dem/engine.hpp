#pragma once
// The 2D DEM engine: discs (SoA), Verlet neighbour list from a cell grid, contacts with persistent
// history, the bond law at every disc-disc contact, frictionless linear-spring walls, leapfrog
// integration with rotation, local non-viscous and/or contact viscous damping.
//
// Step (leapfrog, as PFC): forces at x(t) from velocities v(t−Δt/2); v(t+Δt/2) = v(t−Δt/2) +
// Δt·(F + F_damp)/m; x(t+Δt) = x(t) + Δt·v(t+Δt/2); the same for ω and θ. Walls move by vel·Δt.
//
// Contacts: pair (i < j) entries of the Verlet list, sorted by (i, j), each with a BondState and a
// bond reference gap. Rebuilt from a cell grid when a disc or a wall has moved more than skin/2
// since the last build; the history of every pair present in both lists is carried over, and an
// intact bond is kept even if its discs drift beyond the list's cutoff. A pair that appears in
// the list for the first time starts unbonded with zero shear force.
//
// Determinism: on several threads, forces are computed per contact (pass 1) and then summed per
// disc in a fixed order (pass 2, fused with the integration); on one thread, one pass adds each contact's
// force to both discs in list order, which is the same order of additions. Results therefore do not depend on
// the number of OpenMP threads: the same input gives bit-identical output on 1 or 16 threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/dem/particles.hpp"
#include "bondlab/dem/walls.hpp"

namespace bondlab::dem {

struct EngineSettings {
  double time_step = 0.0;         // requested Δt [s]; 0: safety·Δt_crit. Above Δt_crit is refused.
  double time_step_safety = 0.2;  // fraction of Δt_crit used when time_step is 0
  double skin = 1.0e-3;           // Verlet skin [m]
  double local_damping = 0.0;     // α of PFC's local non-viscous damping, 0 <= α < 1
  double contact_damping = 0.0;   // β, normal viscous damping as a fraction of critical (m_eff)
  double wall_k_n = 0.0;          // disc-wall normal stiffness [N/m]; 0: the law's k_c
  double gravity_y = 0.0;         // body acceleration along y [m/s²] (negative: down)
  double thickness = 1.0;         // disc thickness [m]
};

// One contact as stored in files (snapshots, checkpoints): the pair, its law state and the
// reference gap of its bond.
struct ContactRecord {
  std::int32_t i = 0, j = 0;
  contactlaw::BondState state;
  double gap0 = 0.0;            // overlap at bond formation when negative (a bond formed across a gap)
  double f_n = 0.0, f_s = 0.0;  // last forces (output only)
};

struct BondCounts {
  std::int64_t formed = 0;  // bonds formed by bond_contacts()
  std::int64_t intact = 0;
  std::int64_t broken_tension = 0;  // cumulative since bonding
  std::int64_t broken_shear = 0;
  std::int64_t crushed = 0;
};

// Δt_crit = 2/ω_max for leapfrog, with ω_max of the stiffest two-disc mode of the smallest discs:
// normal ω² = 2k_n/m_min (m_eff = m/2) and coupled shear-rotation ω² = 6k_s/m_min (relative
// tangential translation with counter-rotation, I = m r²/2); a disc against a wall, ω² = k_w/m,
// is softer. The safety factor covers the coordination of a dense packing (Gershgorin: ω_max grows
// like √(z/2), i.e. ×1.7 for z = 6).
[[nodiscard]] double critical_time_step(double min_mass, double k_n, double k_s, double k_wall);

class Engine {
 public:
  // Throws std::invalid_argument when the requested time step exceeds the critical one.
  Engine(Particles particles, Walls walls, const contactlaw::BondLaw& law, EngineSettings settings);

  void step();
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  // Forms an intact bond (the law's bonded_state) at every disc-disc contact whose gap is at
  // most `gap_tolerance` [m]; a bond across a gap is stress-free at formation. Returns the count.
  std::int64_t bond_contacts(double gap_tolerance);
  // Replaces the law (e.g. from frictional preparation to the bonded test). Keeps contact states.
  void set_law(const contactlaw::BondLaw& law) {
    law_ = law;
    build_list();  // the damping coefficients depend on the law's k_n
  }

  [[nodiscard]] const contactlaw::BondLaw& law() const noexcept { return law_; }
  [[nodiscard]] Particles& particles() noexcept { return p_; }
  [[nodiscard]] const Particles& particles() const noexcept { return p_; }
  [[nodiscard]] Walls& walls() noexcept { return walls_; }
  [[nodiscard]] const Walls& walls() const noexcept { return walls_; }
  [[nodiscard]] const EngineSettings& settings() const noexcept { return s_; }
  [[nodiscard]] double time_step() const noexcept { return dt_; }
  [[nodiscard]] double critical_time_step() const noexcept { return dt_crit_; }
  [[nodiscard]] double wall_stiffness() const noexcept { return k_wall_; }
  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] std::int64_t steps_done() const noexcept { return steps_; }
  [[nodiscard]] std::int64_t list_builds() const noexcept { return builds_; }

  // Diagnostics (serial, computed on demand).
  [[nodiscard]] double kinetic_energy() const;  // translational + rotational [J]
  // mean |net force on a disc| / mean |disc-disc contact force|; PFC's equilibrium measure.
  [[nodiscard]] double unbalanced_force_ratio() const;
  [[nodiscard]] std::int64_t disc_contacts() const;  // disc-disc pairs in contact (or bonded)
  [[nodiscard]] double coordination_number() const;  // 2·contacts / discs
  [[nodiscard]] BondCounts bond_counts() const;
  [[nodiscard]] double elastic_energy() const;     // ½k u_n² + f_s²/(2k_s) at disc-disc and wall contacts
  [[nodiscard]] std::size_t memory_bytes() const;  // capacity of every array the engine holds

  // Contacts that carry force or an intact bond, in list order (files, analysis).
  [[nodiscard]] std::vector<ContactRecord> contact_records() const;
  // Restores history from records (a checkpoint); the list is rebuilt around it.
  void restore(const std::vector<ContactRecord>& records, const BondCounts& counts, double time,
               std::int64_t steps);

 private:
  void build_list();
  void contact_forces();
  template <bool kDamped>
  void contact_forces_impl();
  void wall_forces();
  void integrate();
  template <bool kLocalDamping, bool kGravity>
  void integrate_impl();

  Particles p_;
  Walls walls_;
  contactlaw::BondLaw law_;
  EngineSettings s_;
  double dt_ = 0.0, dt_crit_ = 0.0, k_wall_ = 0.0;
  double time_ = 0.0;
  std::int64_t steps_ = 0, builds_ = 0;
  std::int64_t formed_ = 0, broken_tension_ = 0, broken_shear_ = 0, crushed_ = 0;

  // Verlet list, sorted by (i, j); per-pair history and last force.
  std::vector<std::int32_t> ci_, cj_;
  std::vector<contactlaw::BondState> state_;
  std::vector<double> gap0_;
  std::vector<double> damping_;                // per-pair viscous coefficient (empty without contact damping)
  std::vector<double> cfx_, cfy_, cfs_, cfn_;  // force on j (x, y), shear and normal force
  // Disc -> its contacts: as i a contiguous range [i_begin_[a], i_begin_[a+1]); as j via CSR.
  std::vector<std::int32_t> i_begin_, j_begin_, j_index_;
  // Discs within reach of each wall at the last build.
  std::array<std::vector<std::int32_t>, 4> near_wall_;
  std::vector<double> fwx_, fwy_;     // wall force on each disc of the current step
  bool gather_pending_ = false;       // parallel pass stored per-contact forces, not yet summed
  std::vector<double> fx_, fy_, tq_;  // net force and Σ f_s on each disc (before damping)
  std::vector<double> x_ref_, y_ref_;
  std::array<double, 4> wall_ref_{};
  // Scratch for the build (kept to avoid allocation).
  std::vector<std::int32_t> cell_start_, cell_items_, scratch_;
  std::vector<std::int32_t> new_i_, new_j_;
  std::vector<contactlaw::BondState> new_state_;
  std::vector<double> new_gap0_;
};

}  // namespace bondlab::dem
