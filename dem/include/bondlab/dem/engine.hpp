#pragma once
// The 2D DEM engine: discs (SoA), Verlet neighbour list from a cell grid, contacts with persistent
// history, the bond law at every disc-disc contact, frictionless linear-spring walls, leapfrog
// integration with rotation, local non-viscous and/or contact viscous damping.
//
// Step (leapfrog, as PFC): forces at x(t) from velocities v(t−Δt/2); v(t+Δt/2) = v(t−Δt/2) +
// Δt·(F + F_damp)/m; x(t+Δt) = x(t) + Δt·v(t+Δt/2); the same for ω and θ. Walls move by vel·Δt.
//
// The law: any law of contactlaw (AnyLaw: the base law or the base law extended by effects). The
// engine dispatches on it once per step into a loop typed on the law, so the base law's loop is
// the effect-free code; the per-contact state is the law's own State, which the engine stores and
// hands back to the law but never interprets beyond its status (broken-bond counts, list upkeep).
// What the engine hands the law is the relative displacement increment of each contact
// (ContactKinematics: du_n from the overlap, du_s from the relative tangential velocity); what it
// gets back is the pair of forces. It also asks the law whether an open contact may skip the
// update (rests_open), its stiffnesses for the critical time step and its elastic energy.
//
// Contacts: pair (i < j) entries of the Verlet list, sorted by (i, j), each with the law's state
// and a bond reference gap. Rebuilt from a cell grid when a disc or a wall has moved more than skin/2
// since the last build; the history of every pair present in both lists is carried over, and an
// intact bond is kept even if its discs drift beyond the list's cutoff. A pair that appears in
// the list for the first time starts unbonded with zero shear force.
//
// One pass per step: the discs are split into contiguous index ranges, one per thread. Each range
// walks its discs in order; for disc i it computes the forces of i's contacts (i, j > i), adds them
// to i and to j; it integrates its discs once the walk has passed them. It does so block by block
// (a block prepared, walked, then integrated), so that a large bed is read from memory once per
// step rather than once for each of the three. A contact whose j lies in a later range ("cross"
// contact) is computed by j's range first thing in the step and handed to i's range through a
// ready flag, which i's range finds set long before it needs it (cross contacts join the last
// discs of a range); apart from that the threads meet only at the end of the step.
// Prepared samples are numbered in spatial strips (spatially_ordered), so cross contacts are few,
// and the ranges' sizes follow the threads' measured speed.
//
// The team: OpenMP's thread count, or one thread where that is measured faster (TeamTuner: a
// shared machine, a machine whose cores do not pay for work this fine-grained).
//
// Determinism: every disc sums its forces in one fixed order whatever the ranges are — its wall
// force, then its contacts as j in list order (cross contacts come first because the list is sorted
// by i), then its contacts as i in list order. Results therefore do not depend on the number of
// OpenMP threads: the same input gives bit-identical output on 1 or 16 threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/dem/particles.hpp"
#include "bondlab/dem/team_tuner.hpp"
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
  // Measure the step on one thread and on OpenMP's team now and then, and run on the faster
  // (TeamTuner); false: always the team OpenMP offers.
  bool adapt_threads = true;
  // The base law's contacts four at a time in AVX2 lanes where the processor has them (x86-64),
  // and the integration in AVX2 code; false: the scalar walk and the baseline integration. The
  // results are the same bit for bit either way (tested).
  bool simd_contacts = true;
  // ... while intact bonds are at most this share of the list's pairs: where most contacts are
  // intact bonds the scalar walk's branches are predicted and it is the faster (paper sample,
  // bonded shearing with 56 % of the pairs intact: the SIMD walk 10-13 % slower; the LAMMPS
  // problem, no bonds: 23-32 % faster; about even at 40 %).
  double simd_max_intact_share = 0.4;
  // A law whose effect list is exactly [strength_scatter] or [rolling_friction] runs a statically
  // typed law with that effect (the base law's rules, scalar and in AVX2 lanes, plus the effect's)
  // instead of the effect list's virtual hooks; false: the general path of the extended law. The
  // results are the same bit for bit either way (tests/dem/effect_fast_path_test.cpp).
  bool effect_fast_paths = true;
};

// One contact as stored in files (snapshots, checkpoints): the pair, its law state and the
// reference gap of its bond. The state is the extended law's (a superset of every law's state);
// for the base law its history fields stay zero.
struct ContactRecord {
  std::int32_t i = 0, j = 0;
  contactlaw::ExtendedState state;
  double gap0 = 0.0;            // overlap at bond formation when negative (a bond formed across a gap)
  double f_n = 0.0, f_s = 0.0;  // last forces (output only)
  double moment = 0.0;          // last rolling moment, resisting θ_j − θ_i (output only)
};

// What the contacts' records carry beyond the base law's state, for the files that save them: for
// a law with effects, the rolling spring and moment and the effects' history variables (named
// "effect.variable", in slot order); for the base law, nothing (its files are as they always were).
struct ContactHistoryLayout {
  bool extended = false;
  std::vector<std::string> names;
  friend bool operator==(const ContactHistoryLayout&, const ContactHistoryLayout&) = default;
};
[[nodiscard]] ContactHistoryLayout history_layout(const contactlaw::AnyLaw& law);

// Bonds that failed in one step (per range, then summed).
struct BondBreaks {
  std::int64_t broken_tension = 0, broken_shear = 0, crushed = 0;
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
// ... and of a rolling spring k_r between the discs of least moment of inertia: the relative
// rotation's ω² = 2k_r/I_min (I_eff = I/2). Infinite without rolling stiffness.
[[nodiscard]] double critical_time_step_rolling(double min_inertia, double k_r);

class Engine {
 public:
  // Throws std::invalid_argument when the requested time step exceeds the critical one.
  Engine(Particles particles, Walls walls, const contactlaw::AnyLaw& law, EngineSettings settings);

  void step();
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  // Forms an intact bond (the law's bonded_state) at every disc-disc contact whose gap is at
  // most `gap_tolerance` [m]; a bond across a gap is stress-free at formation. Returns the count.
  // Each bond's identity (for effects that draw a property per bond) is its pair's key plus
  // `identity_offset` (a rod test gives its one bond the specimen's identity this way).
  std::int64_t bond_contacts(double gap_tolerance, std::uint64_t identity_offset = 0);
  // Replaces the law (e.g. from frictional preparation to the bonded test). Keeps contact states
  // (the history fields an extended law adds start at zero; going back to the base law drops them).
  void set_law(const contactlaw::AnyLaw& law);

  [[nodiscard]] const contactlaw::AnyLaw& law() const noexcept { return law_; }
  [[nodiscard]] const contactlaw::BondParameters& law_parameters() const noexcept {
    return contactlaw::parameters_of(law_);
  }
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
  // How the step's team is chosen (settings().adapt_threads); the tuning can be replaced (tests,
  // benchmarks).
  [[nodiscard]] const TeamTuner& team_tuner() const noexcept { return tuner_; }
  // Whether the steps of the base law run its contacts in AVX2 lanes (settings().simd_contacts
  // and a processor that has AVX2).
  [[nodiscard]] bool simd_contacts_active() const noexcept;
  // Which contact kernel the steps run and, where it is the scalar walk, why (the run's log and
  // summary.json record it): the AVX2 lanes run the base law's own rules (Law::without_bond,
  // Law::intact_trial), alone or with strength_scatter or rolling_friction as the only effect
  // (EngineSettings::effect_fast_paths); any other law with effects runs on the scalar walk.
  [[nodiscard]] std::string contact_kernel() const;
  void set_team_tuning(const TeamTuner::Options& options) { tuner_ = TeamTuner(options); }

  // Diagnostics (serial, computed on demand).
  [[nodiscard]] double kinetic_energy() const;  // translational + rotational [J]
  // mean |net force on a disc| / mean |disc-disc contact force|; PFC's equilibrium measure.
  [[nodiscard]] double unbalanced_force_ratio() const;
  [[nodiscard]] std::int64_t disc_contacts() const;  // disc-disc pairs in contact (or bonded)
  [[nodiscard]] double coordination_number() const;  // 2·contacts / discs
  [[nodiscard]] BondCounts bond_counts() const;
  [[nodiscard]] double elastic_energy() const;  // the law's springs (½k u_n² + ½k_s u_s²) and the walls' [J]
  [[nodiscard]] std::size_t memory_bytes() const;  // capacity of every array the engine holds

  // Contacts that carry force or an intact bond, in list order (files, analysis).
  [[nodiscard]] std::vector<ContactRecord> contact_records() const;
  // Restores history from records (a checkpoint); the list is rebuilt around it.
  void restore(const std::vector<ContactRecord>& records, const BondCounts& counts, double time,
               std::int64_t steps);

 private:
  void build_list();
  void partition(int ranges);  // disc ranges and their cross contacts for `ranges` threads
  void rebalance();            // new work shares from the measured time of each range
  void sum_wall_forces();      // walls_.force and walls_.contacts from the step's per-disc wall forces
  [[nodiscard]] std::int64_t count_intact_bonds() const;  // intact states in the list
  void advance();                                         // contact forces and integration, one pass

  // The per-contact states of the list, of the law's State type.
  template <class State>
  struct History {
    std::vector<State> state;        // per pair of the list
    std::vector<State> cross_state;  // a cross contact's state after its update
    std::vector<State> new_state;    // scratch for the build
  };
  using AnyHistory = std::variant<History<contactlaw::BondState>, History<contactlaw::ExtendedState>>;
  // Calls f(law, history) with the law's type and the history of its State type.
  template <class F>
  decltype(auto) with_law(F&& f);
  template <class F>
  decltype(auto) with_law(F&& f) const;
  template <class Law>
  void merge_list(const Law& law, History<typename Law::State>& h);  // the build's merge with the old list
  template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
  void advance_impl(const Law& law, History<typename Law::State>& h);
  // The phases of one pass over the discs (step.cpp), typed on the law and the settings.
  template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
  class StepPass;
  [[nodiscard]] int team_for_step();  // the threads of the next step (ranges)
  // After the pass: bonds broken, work shares, the walls' totals and motion, a list build if due.
  void finish_step(int ranges, bool repartitioned, double step_started);

  Particles p_;
  Walls walls_;
  contactlaw::AnyLaw law_;
  AnyHistory history_;  // index() == law_.index()
  EngineSettings s_;
  double dt_ = 0.0, dt_crit_ = 0.0, k_wall_ = 0.0;
  double time_ = 0.0;
  std::int64_t steps_ = 0, builds_ = 0;
  std::int64_t formed_ = 0, broken_tension_ = 0, broken_shear_ = 0, crushed_ = 0;

  // Verlet list, sorted by (i, j); per-pair history and last force.
  std::vector<std::int32_t> ci_, cj_;
  std::vector<double> gap0_;
  std::vector<double> damping_;    // per-pair viscous coefficient (empty without contact damping)
  std::vector<double> cfs_, cfn_;  // last shear and normal force of each pair
  std::vector<double> cfm_;        // last moment of each pair (laws with effects only; else empty)
  // Disc -> its contacts as i: the contiguous range [i_begin_[a], i_begin_[a+1]) of the list.
  std::vector<std::int32_t> i_begin_;
  // Threads' disc ranges [range_begin_[t], range_begin_[t+1]); valid while partitioned_for_ > 0.
  int partitioned_for_ = 0;
  std::vector<std::int32_t> range_begin_;
  std::vector<double> range_share_;  // fraction of the work given to each range (sums to 1)
  struct alignas(64) RangeClock {    // one cache line each: every thread writes its own
    double seconds = 0.0;
  };
  std::vector<RangeClock> range_clock_;  // per range: time from fork to its end, since the last rebalance
  struct alignas(64) RangeTally {        // what a range counts in one step
    BondBreaks breaks;
    double max_d2 = 0.0;  // largest squared displacement since the last build
    // How far the range's discs are prepared for the walk (forces zeroed, lanes, wall forces),
    // and each wall's next near-wall entry.
    std::int32_t prepared = 0;
    std::array<std::int32_t, 4> wall_next{};
  };
  std::vector<RangeTally> range_tally_;
  struct alignas(64) ReadyFlag {  // the pass whose cross contacts a range has computed
    std::int64_t pass = 0;
  };
  std::vector<ReadyFlag> cross_ready_;
  std::int64_t pass_ = 0;                  // advance() calls, the token of the ready flags
  std::vector<std::int32_t> cross_owner_;  // range that computes each cross contact (owns its j)
  int balance_steps_ = 0;
  int thread_cap_ = 0;  // > 0: the smaller team OpenMP gave at the last step (reset at each build)
  TeamTuner tuner_;
  int step_team_ = 0;  // threads of the step in progress (the list build at its end uses as many)
  // Cross contacts in list order (those of range t from cross_begin_[t]), their stored force on j
  // and whether they touch; cross_by_j_ orders them by j (stable), range t's from cross_in_begin_[t].
  std::vector<std::int32_t> cross_, cross_begin_, cross_by_j_, cross_in_begin_;
  std::vector<double> cross_fx_, cross_fy_, cross_fs_, cross_fn_, cross_gap0_, cross_m_;
  std::vector<unsigned char> cross_active_;
  // Discs within reach of each wall at the last build.
  std::array<std::vector<std::int32_t>, 4> near_wall_;
  // Per near-wall disc: the normal force of the current step and whether it touches; each
  // thread's entries are [near_wall_begin_[w][t], near_wall_begin_[w][t+1]).
  std::array<std::vector<std::int32_t>, 4> near_wall_begin_;
  std::array<std::vector<double>, 4> wall_f_;
  std::array<std::vector<unsigned char>, 4> wall_touch_;
  std::vector<double> fx_, fy_, tq_;  // net force and Σ f_s on each disc (before damping)
  std::vector<double> mq_;            // Σ of the contact moments on each disc (laws with effects)
  // Each disc's kinematics in one cache line, copied from p_ as each block of a step is prepared,
  // for the SIMD contact kernel (two loads per disc instead of one gather per quantity). By disc,
  // or, on a bed larger than a block and its reach, in a ring per range that stays in cache
  // (advance_impl).
  struct alignas(64) DiscLanes {
    double x, y, vx, vy, w, r, unused0, unused1;
  };
  std::vector<DiscLanes> lanes_;
  std::int32_t lane_span_ = 0;       // largest j − i of the list's pairs (the reach of a block's lanes)
  std::int64_t intact_in_list_ = 0;  // intact bonds among the list's pairs (which walk a step takes)
  std::vector<double> x_ref_, y_ref_;
  std::array<double, 4> wall_ref_{};
  // Scratch for the build (kept to avoid allocation).
  std::vector<std::int32_t> cell_start_, cell_items_, scratch_;
  std::vector<std::int32_t> new_i_, new_j_;
  std::vector<std::vector<std::int32_t>> candidates_;  // per thread block: candidate j of each i, sorted
  std::vector<std::int32_t> candidate_count_;          // candidates of each disc i
  std::vector<double> new_gap0_;
};

}  // namespace bondlab::dem
