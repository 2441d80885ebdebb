// One step of the engine: a single pass over the discs in ranges, one per thread. Its phases, in
// the order a range runs them (Engine::StepPass):
//   1. head     — the cross contacts whose j the range owns, computed first and handed to i's range;
//   2. prepare  — a block of the range's discs made ready for the walk: forces zeroed, AVX2 lanes
//                 refreshed, wall forces added;
//   3. walk     — the block's contacts (scalar, or the two-pass AVX2 walk of the base law and of
//                 the fast laws of effect_laws.hpp), each disc's forces summed in one fixed order;
//   4. integrate — the block's leapfrog, once no later contact of the step reads it.
// Then, on one thread (Engine::finish_step): the bonds broken, the work shares, the walls' totals
// and motion, and a list build when a disc or a wall has moved more than half the skin.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <thread>

#include "contact_kernel.hpp"
#include "contact_kernel_avx2.hpp"
#include "effect_laws.hpp"
#include "engine_internal.hpp"
#include "integration.hpp"

namespace bondlab::dem {

using namespace engine_detail;

// The arrays and constants of one pass, and its phases. Constructed once per step (the arrays may
// have moved at the last list build); every pointer is read once into a member, so that the
// phases work on registers, not on the engine's vectors.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
class Engine::StepPass {
 public:
  using State = typename Law::State;
  // Laws with effects may have a rolling direction: their contacts' moments are recorded per pair
  // and summed per disc. A fast law without one (strength_scatter) records its zero moments but
  // sums none: the sums would stay +0, and a disc's torque, a sum from +0 that is never −0, plus
  // +0 is itself.
  static constexpr bool kMoment = !Law::kBase;
  static constexpr bool kMomentSums = LawTraits<Law>::kRolling;
  // A local copy of the base law or a fast law (effect_laws.hpp): the update inlines against
  // registers. The extended law (a list of effects behind virtual calls) is used where it is, to
  // copy no vector per step.
  using LawHeld = std::conditional_t<Law::kBase || LawTraits<Law>::kFast, const Law, const Law&>;

  StepPass(Engine& e, const Law& law, History<State>& h, int ranges);
  void run();  // heads and walks of every range, on one thread or one per range

 private:
  [[nodiscard]] DiscLanes* range_lanes(int t) const {
    return lanes_ != nullptr && ring_ > 0 ? lanes_ + static_cast<std::ptrdiff_t>(t) * ring_ : lanes_;
  }
  void prepare(int t, std::int32_t to);
  void prepare_wall_forces(int t, std::int32_t to);
  void head(int t);
  template <bool kCross>
  void contact_loop(std::int32_t from, std::int32_t to, std::int32_t end, std::int32_t& next_cross,
                    RangeTally& c, const DiscLanes* own_lanes);
  // The arrays the contact loop writes, as local copies (see contact_loop).
  struct LoopArrays {
    const std::int32_t* cj;
    const double* damping;
    State* state;
    double *gap0, *cfn, *cfs, *fx, *fy, *tq, *mq, *cfm;
  };
  // The forces on one disc, summed over its contacts in registers.
  struct DiscSums {
    double x, y, t, m;
  };
  [[gnu::always_inline]] inline void own_contacts(const Law& law, const DiscView& view, double step,
                                                  const LoopArrays& a, std::int32_t i, std::int32_t first,
                                                  std::int32_t first_cross, DiscSums& s, RangeTally& c);
  [[gnu::always_inline]] inline void take_cross_contact(std::int32_t q, std::int32_t k, const LoopArrays& a,
                                                        DiscSums& s);
  template <bool kCross>
  void walk(int t);
  void affine_field();

  Engine& e_;
  LawHeld law_;
  const int ranges_;
  const double dt_;
  bool has_avx2_ = false, use_avx2_ = false;
  // Lanes of the SIMD kernel: by disc, or a ring per range on a bed larger than a block's reach.
  std::int32_t ring_ = 0, lane_mask_ = -1;
  bool large_bed_ = false;
  DiscLanes* lanes_ = nullptr;
#ifdef BONDLAB_DEM_AVX2
  cl::LaneConstants<double> lane_constants_{};
#endif
  double ax_ = 0.0, gx_ = 0.0, ay_ = 0.0, gy_ = 0.0;  // the walls' affine velocity field
  const std::int32_t *ci_, *cj_, *ib_;
  double *x_, *y_, *vx_, *vy_, *th_, *w_;
  const double *r_, *im_, *ii_, *xr_, *yr_, *damping_;
  DiscView discs_;
  State* state_;
  double *gap0_, *cfs_, *cfn_, *fx_, *fy_, *tq_;
  double* mq_ = nullptr;                        // kMomentSums
  double *cfm_ = nullptr, *cross_m_ = nullptr;  // kMoment
  const std::int32_t *range_begin_, *cross_, *cross_begin_, *cross_by_j_, *cross_in_begin_, *cross_owner_;
  double *cross_fx_, *cross_fy_, *cross_fs_, *cross_fn_, *cross_gap0_;
  State* cross_state_;
  unsigned char* cross_active_;
  RangeClock* range_clock_;
  RangeTally* tally_;
  ReadyFlag* cross_ready_;
  std::int64_t token_ = 0;
};

template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::StepPass(Engine& e, const Law& law,
                                                                  History<State>& h, int ranges)
    : e_(e), law_(law), ranges_(ranges), dt_(e.dt_) {
  has_avx2_ = e.simd_contacts_active();  // the integration's AVX2 code, and the walk's:
  // the two-pass walk while intact bonds are at most simd_max_intact_share of the list's pairs.
  use_avx2_ = has_avx2_ && static_cast<double>(e.intact_in_list_) <=
                               e.s_.simd_max_intact_share * static_cast<double>(e.ci_.size());
  // The lanes a range's walk reads are those of its discs from the block being walked up to the
  // block's largest j: at most a block plus the list's largest j − i. On a bed larger than that
  // window each range keeps its lanes in a ring of that many slots (a power of two; disc a in slot
  // a & (slots − 1)), which stays in cache: lanes for every disc, written and read back once a
  // step, were 128 bytes of memory traffic per disc on a bed too large for the cache.
  const auto n = static_cast<std::int32_t>(e.p_.size());
  const auto ring_slots =
      static_cast<std::int32_t>(std::bit_ceil(static_cast<std::uint32_t>(kFusedDiscs + e.lane_span_ + 1)));
  ring_ = ring_slots < n ? ring_slots : 0;  // 0: lanes by disc
  large_bed_ = ring_ > 0;                   // the step streams the arrays from memory: prefetch
  const std::size_t lane_slots = ring_ > 0
                                     ? static_cast<std::size_t>(ring_) * static_cast<std::size_t>(ranges)
                                     : static_cast<std::size_t>(n);
  constexpr bool kLanes = LawTraits<Law>::kLanes;  // the base law and the fast laws
  if (kLanes && use_avx2_ && e.lanes_.size() != lane_slots) e.lanes_.resize(lane_slots);
  lanes_ = kLanes && use_avx2_ ? e.lanes_.data() : nullptr;
  lane_mask_ = ring_ > 0 ? ring_ - 1 : -1;
#ifdef BONDLAB_DEM_AVX2
  if constexpr (LawTraits<Law>::kLanes) lane_constants_ = law.lane_constants();
#endif
  ci_ = e.ci_.data();
  cj_ = e.cj_.data();
  ib_ = e.i_begin_.data();
  x_ = e.p_.x.data();
  y_ = e.p_.y.data();
  vx_ = e.p_.vx.data();
  vy_ = e.p_.vy.data();
  th_ = e.p_.theta.data();
  w_ = e.p_.omega.data();
  r_ = e.p_.r.data();
  im_ = e.p_.inv_mass.data();
  ii_ = e.p_.inv_inertia.data();
  discs_ = DiscView{x_, y_, vx_, vy_, w_, r_};
  xr_ = e.x_ref_.data();
  yr_ = e.y_ref_.data();
  damping_ = e.damping_.data();
  state_ = h.state.data();
  gap0_ = e.gap0_.data();
  cfs_ = e.cfs_.data();
  cfn_ = e.cfn_.data();
  fx_ = e.fx_.data();
  fy_ = e.fy_.data();
  tq_ = e.tq_.data();
  if constexpr (kMomentSums) {
    if (e.mq_.size() != e.p_.size()) e.mq_.assign(e.p_.size(), 0.0);
    mq_ = e.mq_.data();
  }
  if constexpr (kMoment) {
    if (e.cfm_.size() != e.ci_.size()) e.cfm_.assign(e.ci_.size(), 0.0);
    if (e.cross_m_.size() != e.cross_fn_.size()) e.cross_m_.assign(e.cross_fn_.size(), 0.0);
    cfm_ = e.cfm_.data();
    cross_m_ = e.cross_m_.data();
  }
  range_begin_ = e.range_begin_.data();
  cross_ = e.cross_.data();
  cross_begin_ = e.cross_begin_.data();
  cross_by_j_ = e.cross_by_j_.data();
  cross_in_begin_ = e.cross_in_begin_.data();
  cross_owner_ = e.cross_owner_.data();
  cross_fx_ = e.cross_fx_.data();
  cross_fy_ = e.cross_fy_.data();
  cross_fs_ = e.cross_fs_.data();
  cross_fn_ = e.cross_fn_.data();
  cross_gap0_ = e.cross_gap0_.data();
  if (h.cross_state.size() != e.cross_fn_.size()) h.cross_state.resize(e.cross_fn_.size());
  cross_state_ = h.cross_state.data();
  cross_active_ = e.cross_active_.data();
  range_clock_ = e.range_clock_.data();
  tally_ = e.range_tally_.data();
  cross_ready_ = e.cross_ready_.data();
  token_ = ++e.pass_;
  affine_field();
}

// The walls' affine velocity field, v_affine = (ax + gx·x, ay + gy·y): local damping acts on the
// velocity relative to it (Walls::affine_vel; all zero: the absolute velocity).
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::affine_field() {
  if (!(kLocalDamping && e_.walls_.active)) return;
  const auto& wp = e_.walls_.pos;
  const auto& wv = e_.walls_.affine_vel;
  if (wp[kRight] > wp[kLeft]) gx_ = (wv[kRight] - wv[kLeft]) / (wp[kRight] - wp[kLeft]);
  if (wp[kTop] > wp[kBottom]) gy_ = (wv[kTop] - wv[kBottom]) / (wp[kTop] - wp[kBottom]);
  ax_ = wv[kLeft] - gx_ * wp[kLeft];
  ay_ = wv[kBottom] - gy_ * wp[kBottom];
}

// Range t's discs [tally[t].prepared, to) made ready for the walk: forces zeroed, lanes
// refreshed, wall forces added. Called ahead of the walk in blocks (a disc's sums start from its
// wall forces, before any contact adds to them), so that what the walk and then the integration
// read of a block is still in cache: on a large bed three separate sweeps over the arrays each
// streamed them from memory. Every disc gets the same sums in the same order as with one sweep.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::prepare(int t, std::int32_t to) {
  RangeTally& c = tally_[t];
  const std::int32_t from = c.prepared;
  if (to <= from) return;
  // The walk's SIMD kernel reads only the range's own discs (its contacts with other ranges'
  // discs are cross contacts), so each range refreshes its own lanes. Local copies of the
  // pointers, which the compiler keeps in registers.
  const DiscView v = discs_;
  double *const zero_x = fx_, *const zero_y = fy_, *const zero_t = tq_;
  DiscLanes* const own = range_lanes(t);
  const std::int32_t mask = lane_mask_;
  const bool ahead = large_bed_;
  for (std::int32_t a = from; a < to; ++a) {
    if (ahead && (a & 7) == 0) {            // once a cache line
      constexpr std::int32_t kAhead = 128;  // discs
      prefetch(v.x, a + kAhead);
      prefetch(v.y, a + kAhead);
      prefetch(v.vx, a + kAhead);
      prefetch(v.vy, a + kAhead);
      prefetch(v.w, a + kAhead);
      prefetch(v.r, a + kAhead);
      prefetch_write(zero_x, a + kAhead);
      prefetch_write(zero_y, a + kAhead);
      prefetch_write(zero_t, a + kAhead);
    }
    zero_x[a] = 0.0;
    zero_y[a] = 0.0;
    zero_t[a] = 0.0;
    if constexpr (kMomentSums) mq_[a] = 0.0;
    if (own != nullptr) own[a & mask] = {v.x[a], v.y[a], v.vx[a], v.vy[a], v.w[a], v.r[a], 0.0, 0.0};
  }
  prepare_wall_forces(t, to);
  c.prepared = to;
}

// Frictionless linear springs (and dashpots with contact damping) on range t's near-wall discs
// up to disc `to`.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::prepare_wall_forces(int t, std::int32_t to) {
  RangeTally& c = tally_[t];
  const double k_wall = e_.k_wall_, beta = e_.s_.contact_damping;
  for (int wl = 0; e_.walls_.active && wl < 4; ++wl) {
    const bool vertical = wl <= kRight;  // left/right walls push along x
    const double out = outward(wl);
    const double plane = e_.walls_.pos[wl], plane_velocity = e_.walls_.vel[wl];
    const std::int32_t* list = e_.near_wall_[wl].data();
    double* wall_f = e_.wall_f_[wl].data();
    unsigned char* wall_touch = e_.wall_touch_[wl].data();
    const std::int32_t last = e_.near_wall_begin_[wl][t + 1];
    std::int32_t k = c.wall_next[wl];
    for (; k < last && list[k] < to; ++k) {
      const std::int32_t a = list[k];
      // Penetration of the disc beyond the wall plane.
      const double pen = out * ((vertical ? x_[a] : y_[a]) - plane) + r_[a];
      wall_touch[k] = pen > 0.0;
      if (pen <= 0.0) continue;
      double f = k_wall * pen;
      if (beta > 0.0 && im_[a] > 0.0) {
        const double approach = out * ((vertical ? vx_[a] : vy_[a]) - plane_velocity);
        f += wall_dashpot(beta, k_wall, im_[a]) * approach;
      }
      (vertical ? fx_[a] : fy_[a]) -= out * f;
      wall_f[k] = f;
    }
    c.wall_next[wl] = k;
  }
}

// Range t's head: the cross contacts whose j it owns (after those discs are prepared), added to
// j at once and stored for the range that owns i; then it tells that range they are ready.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::head(int t) {
  RangeTally& c = tally_[t];
  c.prepared = range_begin_[t];
  for (int wl = 0; wl < 4; ++wl) c.wall_next[wl] = e_.near_wall_begin_[wl][t];
  const std::int32_t cross_first = cross_in_begin_[t], cross_last = cross_in_begin_[t + 1];
  if (cross_last > cross_first) prepare(t, cj_[cross_[cross_by_j_[cross_last - 1]]] + 1);
  // By j, then in list order: the order of the one-range walk. The contact's new state and
  // forces go to the cross arrays; i's range copies them into the list when it adds the force.
  // (The list's entries of a cross contact share cache lines with entries i's range writes
  // during its walk: writing them here made the two cores fight over those lines.)
  for (std::int32_t e = cross_first; e < cross_last; ++e) {
    const std::int32_t q = cross_by_j_[e];
    const std::int32_t k = cross_[q];
    State pair_state = state_[k];
    double pair_gap0 = gap0_[k];
    PairForce f;
    const bool touching = contact_force<kDamped>(law_, discs_, ci_[k], cj_[k], kDamped ? damping_[k] : 0.0,
                                                 pair_state, pair_gap0, dt_, f, c.breaks);
    cross_active_[q] = touching;
    cross_fx_[q] = f.fx;
    cross_fy_[q] = f.fy;
    cross_fs_[q] = f.fs;
    cross_fn_[q] = f.fn;
    cross_state_[q] = pair_state;
    cross_gap0_[q] = pair_gap0;
    if constexpr (kMoment) cross_m_[q] = f.m;
    if (!touching) continue;
    const std::int32_t j = cj_[k];
    fx_[j] += f.fx;
    fy_[j] += f.fy;
    tq_[j] += f.fs;
    if constexpr (kMomentSums) mq_[j] -= f.m;
  }
  std::atomic_ref<std::int64_t>(cross_ready_[t].pass).store(token_, std::memory_order_release);
}

// Disc i's contacts [first, first_cross) with discs of its own range: each pair's force, added to
// disc j and to i's sums.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
[[gnu::always_inline]] inline void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::own_contacts(
    const Law& law, const DiscView& view, double step, const LoopArrays& a, std::int32_t i,
    std::int32_t first, std::int32_t first_cross, DiscSums& s, RangeTally& c) {
  for (std::int32_t k = first; k < first_cross; ++k) {
    const std::int32_t j = a.cj[k];
    PairForce f;
    if (!contact_force<kDamped>(law, view, i, j, kDamped ? a.damping[k] : 0.0, a.state[k], a.gap0[k], step, f,
                                c.breaks)) {
      if (a.cfn[k] != 0.0 || a.cfs[k] != 0.0) a.cfn[k] = a.cfs[k] = 0.0;
      if constexpr (kMoment) a.cfm[k] = 0.0;
      continue;
    }
    s.x -= f.fx;
    s.y -= f.fy;
    s.t += f.fs;
    a.fx[j] += f.fx;
    a.fy[j] += f.fy;
    a.tq[j] += f.fs;
    a.cfn[k] = f.fn;
    a.cfs[k] = f.fs;
    if constexpr (kMomentSums) {
      s.m += f.m;  // +M on i, -M on j: the moment resists θ_j − θ_i
      a.mq[j] -= f.m;
    }
    if constexpr (kMoment) a.cfm[k] = f.m;
  }
}

// Cross contact q of this range (list entry k of disc i): computed by the range that owns j, whose
// head reads disc i, so disc i waits for it (it is long done: discs with cross contacts sit at the
// end of the range), then takes its force and the pair's state.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
[[gnu::always_inline]] inline void
Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::take_cross_contact(std::int32_t q, std::int32_t k,
                                                                            const LoopArrays& a,
                                                                            DiscSums& s) {
  const std::atomic_ref<std::int64_t> ready(cross_ready_[cross_owner_[q]].pass);
  for (int spin = 0; ready.load(std::memory_order_acquire) != token_;) {
    if (spin < 1000)
      ++spin;
    else
      std::this_thread::yield();  // the owner was descheduled
  }
  if (cross_active_[q]) {
    s.x -= cross_fx_[q];
    s.y -= cross_fy_[q];
    s.t += cross_fs_[q];
    if constexpr (kMomentSums) s.m += cross_m_[q];
  }
  a.state[k] = cross_state_[q];
  a.gap0[k] = cross_gap0_[q];
  a.cfn[k] = cross_fn_[q];
  a.cfs[k] = cross_fs_[q];
  if constexpr (kMoment) a.cfm[k] = cross_m_[q];
}

// The contact loop over discs [from, to) of a range ending at `end`. kCross: the discs may have
// cross contacts. Only the last discs of a range have any (the numbering is spatial), so the
// others run the loop without cross-contact code, which the compiler rewards with tighter code.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
template <bool kCross>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::contact_loop(std::int32_t from, std::int32_t to,
                                                                           std::int32_t end,
                                                                           std::int32_t& next_cross,
                                                                           RangeTally& c,
                                                                           const DiscLanes* own_lanes) {
  // Local copies: the compiler then knows that no store in the loop changes them (through a
  // member it must assume any double store might), and keeps them in registers.
  LawHeld local_law = law_;
  const DiscView view = discs_;
  const double step = dt_;
  const std::int32_t* ib = ib_;
  const LoopArrays a{cj_, damping_, state_, gap0_, cfn_, cfs_, fx_, fy_, tq_, mq_, cfm_};
#ifdef BONDLAB_DEM_AVX2
  if constexpr (LawTraits<Law>::kLanes && !kCross) {
    if (use_avx2_) {
      TwoPassWalk<State> walk_data{reinterpret_cast<const double*>(own_lanes),
                                   lane_mask_,
                                   ci_,
                                   a.cj,
                                   ib,
                                   a.damping,
                                   a.gap0,
                                   a.state,
                                   a.cfn,
                                   a.cfs,
                                   a.fx,
                                   a.fy,
                                   a.tq,
                                   step,
                                   large_bed_};
      if constexpr (LawTraits<Law>::kFast) {
        walk_data.cfm = a.cfm;
        walk_data.mq = a.mq;
        walk_data.k_r = local_law.rolling_stiffness();
        walk_data.mu_r = local_law.rolling_friction();
      }
      from = two_pass_walk<kDamped>(local_law, lane_constants_, view, walk_data, from, to, c.breaks);
    }
  }
#else
  (void)own_lanes;
#endif
  for (std::int32_t i = from; i < to; ++i) {
    // Disc i's contacts as j were all added before (their i is smaller); now its own. They are
    // sorted by j, so its cross contacts (j in a later range) are the last ones.
    DiscSums s{a.fx[i], a.fy[i], a.tq[i], kMomentSums ? a.mq[i] : 0.0};
    const std::int32_t first = ib[i], last = ib[i + 1];
    std::int32_t first_cross = last;
    if constexpr (kCross) {
      while (first_cross > first && a.cj[first_cross - 1] >= end) --first_cross;
    }
    own_contacts(local_law, view, step, a, i, first, first_cross, s, c);
    // This range's cross contacts come in list order.
    for (std::int32_t k = first_cross; kCross && k < last; ++k) take_cross_contact(next_cross++, k, a, s);
    a.fx[i] = s.x;
    a.fy[i] = s.y;
    a.tq[i] = s.t;
    if constexpr (kMomentSums) a.mq[i] = s.m;
  }
}

// Range t's walk: its discs' contacts, then their integration, block by block. kCross: there
// are other ranges.
template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
template <bool kCross>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::walk(int t) {
  RangeTally c{};
  const std::int32_t begin = range_begin_[t], end = range_begin_[t + 1];
  std::int32_t next_cross = cross_begin_[t];
  // The first disc with a cross contact: the i of the range's first one (they are in list order).
  const std::int32_t split =
      kCross && cross_begin_[t] < cross_begin_[t + 1] ? ci_[cross_[cross_begin_[t]]] : end;
  // Each disc is integrated once its contacts are done: no later contact of the step reads it
  // (a contact (i, j) is computed at i < j; a later range's head, which reads this range's
  // discs of cross contacts, was waited for before they were walked).
  const DiscIntegration discs_of_range{x_,
                                       y_,
                                       vx_,
                                       vy_,
                                       th_,
                                       w_,
                                       fy_,
                                       fx_,
                                       tq_,
                                       r_,
                                       im_,
                                       ii_,
                                       xr_,
                                       yr_,
                                       mq_,
                                       dt_,
                                       e_.s_.local_damping,
                                       e_.s_.gravity_y,
                                       ax_,
                                       gx_,
                                       ay_,
                                       gy_,
                                       large_bed_};
  const auto integrate_block = [&](std::int32_t from, std::int32_t to) {
#ifdef BONDLAB_DEM_AVX2
    const double d2 = has_avx2_
                          ? integrate_avx2<kLocalDamping, kGravity, kMomentSums>(discs_of_range, from, to)
                          : integrate<kLocalDamping, kGravity, kMomentSums>(discs_of_range, from, to);
#else
    const double d2 = integrate<kLocalDamping, kGravity, kMomentSums>(discs_of_range, from, to);
#endif
    c.max_d2 = std::max(c.max_d2, d2);
  };
  // With a lane ring a block is never more than kFusedDiscs: the ring holds one and the reach.
  const std::int32_t block =
      ring_ == 0 && split - begin <= 2 * kFusedDiscs ? std::max(split - begin, 1) : kFusedDiscs;
  for (std::int32_t from = begin; from < split;) {
    const std::int32_t to = std::min(split, from + block);
    // The block's contacts add to discs up to their largest j (each disc's last one).
    std::int32_t reach = to;
    for (std::int32_t i = from; i < to; ++i) {
      if (ib_[i + 1] > ib_[i]) reach = std::max(reach, cj_[ib_[i + 1] - 1] + 1);
    }
    prepare(t, reach);
    contact_loop<false>(from, to, end, next_cross, c, range_lanes(t));
    integrate_block(from, to);
    from = to;
  }
  prepare(t, end);
  if constexpr (kCross) {
    contact_loop<true>(split, end, end, next_cross, c, range_lanes(t));
    integrate_block(split, end);
  }
  tally_[t].breaks.broken_tension += c.breaks.broken_tension;
  tally_[t].breaks.broken_shear += c.breaks.broken_shear;
  tally_[t].breaks.crushed += c.breaks.crushed;
  tally_[t].max_d2 = std::max(tally_[t].max_d2, c.max_d2);
}

template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::StepPass<Law, kDamped, kLocalDamping, kGravity>::run() {
  for (int t = 0; t < ranges_; ++t) tally_[t] = RangeTally{};
  if (ranges_ == 1) {
    head(0);
    walk<false>(0);
    return;
  }
  // One range per thread; the only waits are a walk's for the heads it needs, which never
  // wait themselves. A team smaller than asked for (OMP_DYNAMIC, thread limits) runs all
  // heads, then all walks, on one thread: the same sums, in the same order.
  // Each range's time runs from the fork, so that a thread that wakes late gets less work.
  const double forked = now_seconds();
  int team = ranges_;
#pragma omp parallel num_threads(ranges_)
  {
    const int t = omp_get_thread_num();
    if (t == 0) team = omp_get_num_threads();
    if (omp_get_num_threads() == ranges_) {
      head(t);
      walk<true>(t);
      range_clock_[t].seconds += now_seconds() - forked;
    } else if (t == 0) {
      for (int u = 0; u < ranges_; ++u) head(u);
      for (int u = 0; u < ranges_; ++u) walk<true>(u);
    }
  }
  if (team < ranges_) e_.thread_cap_ = team;  // the next step splits for the team it gets
}

int Engine::team_for_step() {
  const auto m = static_cast<std::int64_t>(ci_.size());
  // thread_cap_: the team OpenMP actually gave at the last step, if smaller than asked for
  // (OMP_DYNAMIC, thread limits, nesting); reset at each list build to try the full count again.
  const int offered = m >= kParallelMinimum ? std::max(1, omp_get_max_threads()) : 1;
  int ranges = s_.adapt_threads ? tuner_.team_for_step(offered) : offered;
  if (thread_cap_ > 0) ranges = std::min(ranges, thread_cap_);
  return ranges;
}

void Engine::finish_step(int ranges, bool repartitioned, double step_started) {
  if (s_.adapt_threads && !repartitioned) tuner_.record(ranges, now_seconds() - step_started);
  step_team_ = ranges;
  std::int64_t bt = 0, bs = 0, cr = 0;
  double max_d2 = 0.0;
  for (int t = 0; t < ranges; ++t) {
    bt += range_tally_[t].breaks.broken_tension;
    bs += range_tally_[t].breaks.broken_shear;
    cr += range_tally_[t].breaks.crushed;
    max_d2 = std::max(max_d2, range_tally_[t].max_d2);
  }
  if (ranges > 1 && ++balance_steps_ >= kBalanceSteps) rebalance();
  broken_tension_ += bt;
  broken_shear_ += bs;
  crushed_ += cr;
  intact_in_list_ -= bt + bs + cr;
  sum_wall_forces();
  double wall_move = 0.0;
  for (int wl = 0; wl < 4; ++wl) {
    walls_.pos[wl] += dt_ * walls_.vel[wl];
    wall_move = std::max(wall_move, std::fabs(walls_.pos[wl] - wall_ref_[wl]));
  }
  const double half = 0.5 * s_.skin;
  if (max_d2 > half * half || (walls_.active && wall_move > half)) build_list();
}

template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::advance_impl(const Law& law, History<typename Law::State>& h) {
  const int ranges = team_for_step();
  // The step's time, for the tuner: from the partition (a change of team repartitions) to the
  // end of the pass, without the list build (whose cost does not depend on the team chosen now).
  const double step_started = now_seconds();
  // A step that repartitions (a new team, or the first after a list build) also pays, once, the
  // partition and the wake-up of threads that slept while one thread ran: not what a step on that
  // team costs. Timed, it made a probe on a light step (a loose bed in preparation) find the team
  // "clearly slower" after four steps, and the preparation ran on one thread throughout.
  const bool repartitioned = ranges != partitioned_for_;
  if (repartitioned) partition(ranges);
  StepPass<Law, kDamped, kLocalDamping, kGravity>(*this, law, h, ranges).run();
  finish_step(ranges, repartitioned, step_started);
}

void Engine::advance() {
  const bool damped = s_.contact_damping > 0.0, local = s_.local_damping > 0.0, gravity = s_.gravity_y != 0.0;
  // One dispatch per step on the law, then one instantiation per combination of settings, so that
  // the walk carries no branch on either.
  const auto run = [&]<class Law>(const Law& law, History<typename Law::State>& h) {
    if (damped) {
      if (local)
        gravity ? advance_impl<Law, true, true, true>(law, h) : advance_impl<Law, true, true, false>(law, h);
      else
        gravity ? advance_impl<Law, true, false, true>(law, h)
                : advance_impl<Law, true, false, false>(law, h);
    } else {
      if (local)
        gravity ? advance_impl<Law, false, true, true>(law, h)
                : advance_impl<Law, false, true, false>(law, h);
      else
        gravity ? advance_impl<Law, false, false, true>(law, h)
                : advance_impl<Law, false, false, false>(law, h);
    }
  };
  with_law([&]<class Law>(const Law& law, History<typename Law::State>& h) {
    if constexpr (std::is_same_v<Law, cl::ExtendedLaw>) {
      // An effect list of the fast laws' effects runs that law (effect_laws.hpp; bits by effect).
      switch (s_.effect_fast_paths ? fast_effects_of(law) : 0u) {
        case 1: return run(EffectLaw<1>(law), h);
        case 2: return run(EffectLaw<2>(law), h);
        case 3: return run(EffectLaw<3>(law), h);
        case 4: return run(EffectLaw<4>(law), h);
        case 5: return run(EffectLaw<5>(law), h);
        case 6: return run(EffectLaw<6>(law), h);
        case 7: return run(EffectLaw<7>(law), h);
        default: break;
      }
    }
    run(law, h);
  });
}

void Engine::step() {
  advance();
  time_ += dt_;
  ++steps_;
}

}  // namespace bondlab::dem
