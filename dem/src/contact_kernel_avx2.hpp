#pragma once
// The base law's contacts four at a time in AVX2 lanes, and the two-pass walk that uses them
// (step.cpp): x86-64 with GCC or Clang only (BONDLAB_DEM_AVX2); elsewhere the scalar walk runs.

#include <cmath>
#include <cstdint>

#include "contact_kernel.hpp"
#include "engine_internal.hpp"

namespace bondlab::dem::engine_detail {

// Contacts per chunk of the base law's two-pass walk (step.cpp): their forces stay in L1.
inline constexpr std::int32_t kChunkContacts = 128;

#ifdef BONDLAB_DEM_AVX2
// Four discs' (x, y, vx, vy) rows and (w, r) halves turned into one vector per quantity (a 4×4
// transpose): two loads per disc instead of one gather per quantity. m: 8 doubles per disc
// (x, y, vx, vy, w, r, unused, unused), 64-byte aligned.
struct Avx2Columns {
  __m256d x, y, vx, vy, w, r;
};
__attribute__((target("avx2"), always_inline)) inline Avx2Columns avx2_columns(
    const double* m, std::int32_t ia, std::int32_t ib, std::int32_t ic, std::int32_t ie) {
  const double *a = m + 8 * static_cast<std::ptrdiff_t>(ia), *b = m + 8 * static_cast<std::ptrdiff_t>(ib);
  const double *c = m + 8 * static_cast<std::ptrdiff_t>(ic), *e = m + 8 * static_cast<std::ptrdiff_t>(ie);
  const __m256d ra = _mm256_load_pd(a), rb = _mm256_load_pd(b);
  const __m256d rc = _mm256_load_pd(c), re = _mm256_load_pd(e);
  const __m256d ab_lo = _mm256_unpacklo_pd(ra, rb), ab_hi = _mm256_unpackhi_pd(ra, rb);  // x, vx | y, vy
  const __m256d ce_lo = _mm256_unpacklo_pd(rc, re), ce_hi = _mm256_unpackhi_pd(rc, re);
  const __m128d wa = _mm_load_pd(a + 4), wb = _mm_load_pd(b + 4);
  const __m128d wc = _mm_load_pd(c + 4), we = _mm_load_pd(e + 4);
  const __m256d w_ab = _mm256_castpd128_pd256(_mm_unpacklo_pd(wa, wb));
  const __m256d r_ab = _mm256_castpd128_pd256(_mm_unpackhi_pd(wa, wb));
  return {_mm256_permute2f128_pd(ab_lo, ce_lo, 0x20),
          _mm256_permute2f128_pd(ab_hi, ce_hi, 0x20),
          _mm256_permute2f128_pd(ab_lo, ce_lo, 0x31),
          _mm256_permute2f128_pd(ab_hi, ce_hi, 0x31),
          _mm256_insertf128_pd(w_ab, _mm_unpacklo_pd(wc, we), 1),
          _mm256_insertf128_pd(r_ab, _mm_unpackhi_pd(wc, we), 1)};
}

// The software prefetches of the pairs kAhead after pair k (a bed too large for the cache).
template <bool kDamped, class State>
__attribute__((target("avx2"), always_inline)) inline void prefetch_quad(
    const State* state, const double* damping, const std::int32_t* ci, const std::int32_t* cj,
    const double* cfn, const double* cfs, std::int32_t k) {
  constexpr std::int32_t kAhead = 96;  // pairs
  prefetch(state, k + kAhead);
  prefetch(state, k + kAhead + 2);
  if constexpr (kDamped) prefetch(damping, k + kAhead);
  prefetch(ci, k + kAhead);
  prefetch(cj, k + kAhead);
  prefetch_write(cfn, k + kAhead);
  prefetch_write(cfs, k + kAhead);
}

// The geometry of contacts k .. k+3: the unit normal, the overlap, the relative velocity, the
// tangential displacement increment over dt and the lanes whose discs are apart; for the rolling
// direction, the relative spin ω_j − ω_i and r_i + r_j.
struct QuadGeometry {
  __m256d nx, ny, overlap, dvx, dvy, open;
  cl::lanes::Lanes4 du_s;
  __m256d dw, rs;
};

__attribute__((target("avx2"), always_inline)) inline QuadGeometry quad_geometry(
    const double* m, std::int32_t lane_mask, const std::int32_t* ci, const std::int32_t* cj, std::int32_t k,
    __m256d step) {
  const __m256d sign = _mm256_set1_pd(-0.0), one = _mm256_set1_pd(1.0);
  const Avx2Columns di =
      avx2_columns(m, ci[k] & lane_mask, ci[k + 1] & lane_mask, ci[k + 2] & lane_mask, ci[k + 3] & lane_mask);
  const Avx2Columns dj =
      avx2_columns(m, cj[k] & lane_mask, cj[k + 1] & lane_mask, cj[k + 2] & lane_mask, cj[k + 3] & lane_mask);
  const __m256d dx = _mm256_sub_pd(dj.x, di.x);
  const __m256d dy = _mm256_sub_pd(dj.y, di.y);
  const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
  const __m256d ri = di.r, rj = dj.r;
  const __m256d rs = _mm256_add_pd(ri, rj);
  const __m256d open = _mm256_cmp_pd(d2, _mm256_mul_pd(rs, rs), _CMP_GE_OQ);
  const __m256d dist = _mm256_sqrt_pd(d2);
  const __m256d inv_d = _mm256_div_pd(one, dist);
  const __m256d nx = _mm256_mul_pd(dx, inv_d), ny = _mm256_mul_pd(dy, inv_d);
  const __m256d overlap = _mm256_sub_pd(rs, dist);
  const __m256d dvx = _mm256_sub_pd(dj.vx, di.vx);
  const __m256d dvy = _mm256_sub_pd(dj.vy, di.vy);
  const __m256d spin = _mm256_add_pd(_mm256_mul_pd(di.w, ri), _mm256_mul_pd(dj.w, rj));
  const __m256d vt =
      _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(dvx, sign), ny), _mm256_mul_pd(dvy, nx)), spin);
  return {
      nx, ny, overlap, dvx, dvy, open, cl::lanes::Lanes4(_mm256_mul_pd(vt, step)), _mm256_sub_pd(dj.w, di.w),
      rs};
}

// The statuses of contacts s[0..3], one per lane.
template <class State>
__attribute__((target("avx2"), always_inline)) inline __m256i quad_status(const State* s) {
  return _mm256_set_epi64x(static_cast<long long>(s[3].status), static_cast<long long>(s[2].status),
                           static_cast<long long>(s[1].status), static_cast<long long>(s[0].status));
}
// The lanes whose status is `status` (all bits set): intact bonds, say.
__attribute__((target("avx2"), always_inline)) inline __m256d status_lanes(
    __m256i statuses, cl::BondStatus status = cl::BondStatus::intact) {
  return _mm256_castsi256_pd(
      _mm256_cmpeq_epi64(statuses, _mm256_set1_epi64x(static_cast<long long>(status))));
}

// A quad's forces and new displacements, lane by lane.
struct QuadForces {
  __m256d fn, f_s, u_n, u_s;
};

// Intact bonds on their elastic branches: the law's rule. The bonds that may fail keep their
// displacements for the full law, and their indices go to `full`; returns the new count.
template <class Law, bool kDamped, class LawLanes>
__attribute__((target("avx2"), always_inline)) inline std::int32_t intact_bonds_quad(
    const LawLanes& law, __m256d intact, const QuadGeometry& g, const double* gap0, std::int32_t k,
    cl::lanes::Lanes4 u_n0, cl::lanes::Lanes4 u_s0, __m256d dashpot, QuadForces& out, std::int32_t* full,
    std::int32_t full_count) {
  using cl::lanes::Lanes4;
  const __m256d du_n = _mm256_sub_pd(_mm256_sub_pd(g.overlap, _mm256_loadu_pd(gap0 + k)), u_n0.v);
  const auto bond = cl::BondLaw::intact_trial(law, u_n0, Lanes4(du_n), u_s0, g.du_s);
  const __m256d needs_law = _mm256_and_pd(intact, reinterpret_cast<__m256d>(bond.may_fail.bits));
  // An intact bond's dashpot acts across a gap too.
  const __m256d fn_b = kDamped ? _mm256_add_pd(bond.elastic.f_n.v, dashpot) : bond.elastic.f_n.v;
  out.fn = _mm256_blendv_pd(out.fn, fn_b, intact);
  out.f_s = _mm256_blendv_pd(out.f_s, bond.elastic.f_s.v, intact);
  out.u_n = _mm256_blendv_pd(_mm256_blendv_pd(out.u_n, bond.elastic.u_n.v, intact), u_n0.v, needs_law);
  out.u_s = _mm256_blendv_pd(_mm256_blendv_pd(out.u_s, bond.elastic.u_s.v, intact), u_s0.v, needs_law);
  const int law_lanes = _mm256_movemask_pd(needs_law);
  for (int l = 0; law_lanes != 0 && l < 4; ++l) {
    if ((law_lanes >> l) & 1) full[full_count++] = k + l;
  }
  return full_count;
}

// The quad's new displacements into its states, its forces into the list's and the chunk's arrays
// (offset o in the chunk).
template <class State>
__attribute__((target("avx2"), always_inline)) inline void store_quad(
    const QuadForces& q, const QuadGeometry& g, State* s, double* cfn, double* cfs, std::int32_t k,
    double* out_fx, double* out_fy, double* out_fs, std::int32_t o) {
  alignas(32) double un_lanes[4], us_lanes[4];
  _mm256_store_pd(un_lanes, q.u_n);
  _mm256_store_pd(us_lanes, q.u_s);
  for (int l = 0; l < 4; ++l) {
    s[l].u_n = un_lanes[l];
    s[l].u_s = us_lanes[l];
  }
  _mm256_storeu_pd(cfn + k, q.fn);
  _mm256_storeu_pd(cfs + k, q.f_s);
  _mm256_storeu_pd(out_fx + o, _mm256_add_pd(_mm256_mul_pd(q.fn, g.nx), _mm256_mul_pd(q.f_s, g.ny)));
  _mm256_storeu_pd(out_fy + o, _mm256_sub_pd(_mm256_mul_pd(q.fn, g.ny), _mm256_mul_pd(q.f_s, g.nx)));
  _mm256_storeu_pd(out_fs + o, q.f_s);
}

// What a fast law's quads add (effect_laws.hpp): the rolling spring's constants and where the
// chunk's moments go (rolling_friction).
struct RollingLanes {
  double k_r = 0.0, mu_r = 0.0;
  double* moment = nullptr;  // the chunk's moments, offset as its forces
  double* cfm = nullptr;     // each pair's last moment
};

// An intact bond's trial bounds: the law's, or scaled by each bond's strength factor as update()
// scales its strengths (strength_scatter).
template <class Law, class LawLanes, class State>
__attribute__((target("avx2"), always_inline)) inline LawLanes bond_lanes(const LawLanes& law,
                                                                          const State* s) {
  if constexpr (LawTraits<Law>::kScatter) {
    using cl::lanes::Lanes4;
    const __m256d f = _mm256_set_pd(s[3].history[0], s[2].history[0], s[1].history[0], s[0].history[0]);
    LawLanes scaled = law;
    scaled.minus_R_tb = Lanes4(_mm256_mul_pd(law.minus_R_tb.v, f));
    scaled.R_cb = Lanes4(_mm256_mul_pd(law.R_cb.v, f));
    scaled.peak_floor = Lanes4(_mm256_mul_pd(law.peak_floor.v, f));
    return scaled;
  } else {
    (void)s;
    return law;
  }
}

// The slip under load of the quad's bonds broken in shear (the extended state's bookkeeping):
// update() adds |du_s| while F_n > 0 (which the open lanes, at rest, do not have).
template <class State>
__attribute__((target("avx2"), always_inline)) inline void slip_under_load(State* s, __m256i statuses,
                                                                           __m256d loose_fn,
                                                                           cl::lanes::Lanes4 du_s) {
  const __m256d sliding = _mm256_and_pd(status_lanes(statuses, cl::BondStatus::broken_shear),
                                        _mm256_cmp_pd(loose_fn, _mm256_setzero_pd(), _CMP_GT_OQ));
  const int lanes = _mm256_movemask_pd(sliding);
  if (lanes == 0) [[likely]]
    return;
  alignas(32) double du[4];
  _mm256_store_pd(du, du_s.v);
  for (int l = 0; l < 4; ++l) {
    if ((lanes >> l) & 1) s[l].slip += std::fabs(du[l]);
  }
}

// The rolling spring of the quad's contacts (rolling_friction; RollingFrictionLaw's bonded_moment,
// loose_moment and rests_open in lanes, the same operations): intact bonds on their elastic
// branches turn it without stiffness, contacts without bond that touch carry k_r·u_r up to
// μ_r F_n r̄, open ones put it at rest. The lanes left to the full law (`law_bits`) keep theirs.
__attribute__((target("avx2"), always_inline)) inline void rolling_quad(const RollingLanes& r,
                                                                        const QuadGeometry& g, __m256d intact,
                                                                        __m256d loose_fn, int law_bits,
                                                                        __m256d step, cl::ExtendedState* s,
                                                                        std::int32_t k, std::int32_t o) {
  const __m256d zero = _mm256_setzero_pd(), sign = _mm256_set1_pd(-0.0);
  const __m256d u_r0 = _mm256_set_pd(s[3].u_r, s[2].u_r, s[1].u_r, s[0].u_r);
  const __m256d u_r1 = _mm256_add_pd(u_r0, _mm256_mul_pd(g.dw, step));
  const __m256d bonded_moment = _mm256_mul_pd(zero, u_r1);
  // Without bond: the trial k_r·u_r against the limit max(0, μ_r F_n r̄) (0 without compression).
  const __m256d k_r = _mm256_set1_pd(r.k_r);
  const __m256d trial = _mm256_mul_pd(k_r, u_r1);
  const __m256d pressed = _mm256_cmp_pd(loose_fn, zero, _CMP_GT_OQ);
  const __m256d cap = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(r.mu_r), loose_fn),
                                    _mm256_mul_pd(_mm256_set1_pd(0.5), g.rs));
  const __m256d limit = _mm256_and_pd(cap, _mm256_and_pd(pressed, _mm256_cmp_pd(zero, cap, _CMP_LT_OQ)));
  const __m256d keep = _mm256_cmp_pd(_mm256_andnot_pd(sign, trial), limit, _CMP_LE_OQ);
  const __m256d capped = _mm256_or_pd(_mm256_and_pd(trial, sign), limit);  // copysign(limit, trial)
  // The spring cut back to the cap, where a touching contact without bond is capped (the division
  // only where one is).
  const __m256d capped_loose = _mm256_andnot_pd(keep, _mm256_andnot_pd(_mm256_or_pd(intact, g.open), sign));
  const __m256d u_capped =
      r.k_r > 0.0 && _mm256_movemask_pd(capped_loose) != 0 ? _mm256_div_pd(capped, k_r) : zero;
  const __m256d loose_moment = _mm256_blendv_pd(capped, trial, keep);
  const __m256d loose_u_r = _mm256_blendv_pd(u_capped, u_r1, keep);
  // Open without bond: at rest (a spring at ±0 is left as it is).
  const __m256d rest_u_r = _mm256_blendv_pd(u_r0, zero, _mm256_cmp_pd(u_r0, zero, _CMP_NEQ_UQ));
  const __m256d moment =
      _mm256_blendv_pd(_mm256_blendv_pd(loose_moment, zero, g.open), bonded_moment, intact);
  __m256d u_r = _mm256_blendv_pd(_mm256_blendv_pd(loose_u_r, rest_u_r, g.open), u_r1, intact);
  const __m256d by_law = _mm256_castsi256_pd(_mm256_set_epi64x(-((law_bits >> 3) & 1), -((law_bits >> 2) & 1),
                                                               -((law_bits >> 1) & 1), -(law_bits & 1)));
  u_r = _mm256_blendv_pd(u_r, u_r0, by_law);
  alignas(32) double u_lanes[4];
  _mm256_store_pd(u_lanes, u_r);
  for (int l = 0; l < 4; ++l) s[l].u_r = u_lanes[l];
  _mm256_storeu_pd(r.moment + o, moment);
  _mm256_storeu_pd(r.cfm + k, moment);  // the full law's lanes are overwritten after
}

// The first pass of a chunk four contacts at a time in AVX2 lanes, for k0 <= k < k0 + 4·quads:
// contacts without bond by the law's rule Law::without_bond, intact bonds by Law::intact_trial
// where that rule says they stay on their elastic branches. A bond that may fail is left untouched
// for the full law: its index goes to `full`, and the count is returned. The kernel computes only
// the contact's geometry (normal, overlap, relative tangential motion), its dashpot and the force
// components; every branch of the law and every constant is the law's (law.hpp, lanes.hpp). Each
// lane does the scalar code's operations in its order (IEEE add, multiply, divide and square root
// round alike in a lane and in a scalar register, and the build contracts nothing into FMAs), so a
// contact gets the same bits on either path, on any machine (tests compare the two paths).
// A fast law (effect_laws.hpp) adds its effect's part lane by lane in the same way.
template <class Law, bool kDamped, bool kPrefetch>
__attribute__((target("avx2"))) std::int32_t contact_quads_avx2(
    const cl::LaneConstants<double>& constants, const double* m, std::int32_t lane_mask,
    const std::int32_t* ci, const std::int32_t* cj, const double* damping, const double* gap0,
    typename Law::State* state, double* cfn, double* cfs, std::int32_t k0, std::int32_t quads, double dt,
    double* out_fx, double* out_fy, double* out_fs, std::int32_t* full, const RollingLanes& rolling) {
  using cl::lanes::Lanes4;
  using cl::lanes::Mask4;
  const auto law = constants.as<Lanes4>();
  const __m256d zero = _mm256_setzero_pd();
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d step = _mm256_set1_pd(dt);
  std::int32_t full_count = 0;
  for (std::int32_t q = 0; q < quads; ++q) {
    const std::int32_t k = k0 + 4 * q;
    if constexpr (kPrefetch) prefetch_quad<kDamped>(state, damping, ci, cj, cfn, cfs, k);
    const QuadGeometry g = quad_geometry(m, lane_mask, ci, cj, k, step);
    typename Law::State* s = state + k;
    const __m256i statuses = quad_status(s);
    const __m256d intact = status_lanes(statuses);
    const Lanes4 u_n0 = _mm256_set_pd(s[3].u_n, s[2].u_n, s[1].u_n, s[0].u_n);
    const Lanes4 u_s0 = _mm256_set_pd(s[3].u_s, s[2].u_s, s[1].u_s, s[0].u_s);

    // Without bond (the open ones put at rest): the law's rule.
    const auto loose = cl::BondLaw::without_bond(law, Mask4{reinterpret_cast<cl::lanes::Bits4>(g.open)}, u_n0,
                                                 Lanes4(_mm256_sub_pd(g.overlap, u_n0.v)), u_s0, g.du_s);
    QuadForces out{loose.f_n.v, loose.f_s.v, loose.u_n.v, loose.u_s.v};

    __m256d dashpot = zero;
    if constexpr (kDamped) {
      const __m256d approach =
          _mm256_xor_pd(_mm256_add_pd(_mm256_mul_pd(g.dvx, g.nx), _mm256_mul_pd(g.dvy, g.ny)), sign);
      dashpot = _mm256_mul_pd(_mm256_loadu_pd(damping + k), approach);
      const __m256d pressed = _mm256_andnot_pd(g.open, _mm256_cmp_pd(g.overlap, zero, _CMP_GT_OQ));
      out.fn = _mm256_blendv_pd(out.fn, _mm256_add_pd(out.fn, dashpot), pressed);
    }
    // Intact bonds on their elastic branches (skipped where the quad has none, as in unbonded
    // samples: a branch the processor predicts).
    [[maybe_unused]] const std::int32_t quad_full = full_count;
    if (_mm256_movemask_pd(intact) != 0)
      full_count = intact_bonds_quad<Law, kDamped>(bond_lanes<Law>(law, s), intact, g, gap0, k, u_n0, u_s0,
                                                   dashpot, out, full, full_count);
    if constexpr (LawTraits<Law>::kFast) {
      slip_under_load(s, statuses, loose.f_n.v, g.du_s);
      if constexpr (LawTraits<Law>::kRolling) {
        int law_bits = 0;
        for (std::int32_t e = quad_full; e < full_count; ++e) law_bits |= 1 << (full[e] - k);
        rolling_quad(rolling, g, intact, loose.f_n.v, law_bits, step, s, k, k - k0);
      }
    }
    store_quad(out, g, s, cfn, cfs, k, out_fx, out_fy, out_fs, k - k0);
  }
  return full_count;
}

// What the two-pass walk reads and writes (advance_impl's arrays).
template <class State>
struct TwoPassWalk {
  const double* lanes;     // the range's lanes: disc a's at slot a & lane_mask
  std::int32_t lane_mask;  // all ones (lanes by disc) or the ring's size − 1
  const std::int32_t *ci, *cj, *i_begin;
  const double* damping;
  double* gap0;  // reset where a bond breaks
  State* state;
  double *cfn, *cfs, *fx, *fy, *tq;
  double dt;
  bool prefetch;  // a bed too large for the cache
  // A fast law's moments (effect_laws.hpp): each pair's and their sum on each disc.
  double *cfm = nullptr, *mq = nullptr;
  double k_r = 0.0, mu_r = 0.0;  // rolling_friction's spring
};

// A chunk's forces (and a fast law's moments) per contact, offset from the chunk's first, k0.
struct ChunkForces {
  const double *fx, *fy, *fs, *m;
  std::int32_t k0;
};

// The chunk's forces summed on discs [from, to) in the one-pass walk's order (so the sums are its
// bits); a fast law's moments too: rolling_friction's, +M on i and −M on j (a pair at rest adds +0,
// which changes no sum: none is ever −0); strength_scatter has none (its discs' sums stay +0).
template <bool kFast, bool kRolling>
[[gnu::always_inline]] inline void sum_chunk(const ChunkForces& c, const std::int32_t* ib,
                                             const std::int32_t* cj, double* fx, double* fy, double* tq,
                                             double* mq, double* cfm, std::int32_t from, std::int32_t to) {
  const std::int32_t k0 = c.k0;
  for (std::int32_t i = from; i < to; ++i) {
    double sx = fx[i], sy = fy[i], st = tq[i];
    [[maybe_unused]] double sm = kRolling ? mq[i] : 0.0;
    for (std::int32_t k = ib[i]; k < ib[i + 1]; ++k) {
      const std::int32_t j = cj[k];
      const double f_x = c.fx[k - k0], f_y = c.fy[k - k0], f_s = c.fs[k - k0];
      sx -= f_x;
      sy -= f_y;
      st += f_s;
      fx[j] += f_x;
      fy[j] += f_y;
      tq[j] += f_s;
      if constexpr (kRolling) {
        const double moment = c.m[k - k0];
        sm += moment;
        mq[j] -= moment;
      } else if constexpr (kFast) {
        cfm[k] = 0.0;
      }
    }
    fx[i] = sx;
    fy[i] = sy;
    tq[i] = st;
    if constexpr (kRolling) mq[i] = sm;
  }
}

// The base law's walk over discs [from, to) that have no cross contact, with AVX2: per chunk of
// discs, the contacts' forces four at a time (contact_quads_avx2; the full law for bonds that may
// break and for the chunk's last contacts), then their sums in the one-pass walk's order, so the
// result is the one-pass walk's bit for bit. The one-pass walk branches on whether each contact
// touches, which the processor mispredicts for about every third contact of a frictional packing.
// Returns the first disc not done (a disc with more contacts than a chunk, left to the caller's
// walk).
// Out of line, so that it changes nothing in how the compiler lays out the one-pass walk.
// A fast law's walk adds its moments: rolling_friction's per pair, summed per disc in the same
// order as the forces (the one-pass walk's); strength_scatter's are all zero.
template <bool kDamped, class Law>
[[gnu::noinline]] std::int32_t two_pass_walk(const Law& law_in,
                                             const cl::LaneConstants<double>& lane_constants,
                                             const DiscView& view_in,
                                             const TwoPassWalk<typename Law::State>& w, std::int32_t from,
                                             std::int32_t to, BondBreaks& breaks) {
  using State = typename Law::State;
  constexpr bool kFast = LawTraits<Law>::kFast, kRolling = kFast && LawTraits<Law>::kRolling;
  // Local copies, which no store through a double* can change, so they stay in registers.
  const Law law = law_in;  // the base law or a fast law: small
  const DiscView view = view_in;
  const double dt = w.dt;
  BondBreaks tally{};
  const std::int32_t *ci = w.ci, *cj = w.cj, *ib = w.i_begin;
  const double* damping = w.damping;
  double* gap0 = w.gap0;
  State* state = w.state;
  double *cfn = w.cfn, *cfs = w.cfs, *fx = w.fx, *fy = w.fy, *tq = w.tq;
  [[maybe_unused]] double *const cfm = w.cfm, *const mq = w.mq;
  double chunk_fx[kChunkContacts], chunk_fy[kChunkContacts], chunk_fs[kChunkContacts];
  [[maybe_unused]] double chunk_m[kRolling ? kChunkContacts : 1];
  const RollingLanes rolling{w.k_r, w.mu_r, chunk_m, cfm};
  std::int32_t chunk_full[kChunkContacts];  // the contacts left to the full law
  std::int32_t i = from;
  while (i < to) {
    const std::int32_t k0 = ib[i];
    std::int32_t next = i;
    while (next < to && ib[next + 1] - k0 <= kChunkContacts) ++next;
    if (next == i) break;
    const std::int32_t k1 = ib[next];
    const std::int32_t quads = (k1 - k0) / 4;
    std::int32_t full_count =
        w.prefetch ? contact_quads_avx2<Law, kDamped, true>(lane_constants, w.lanes, w.lane_mask, ci, cj,
                                                            damping, gap0, state, cfn, cfs, k0, quads, dt,
                                                            chunk_fx, chunk_fy, chunk_fs, chunk_full, rolling)
                   : contact_quads_avx2<Law, kDamped, false>(
                         lane_constants, w.lanes, w.lane_mask, ci, cj, damping, gap0, state, cfn, cfs, k0,
                         quads, dt, chunk_fx, chunk_fy, chunk_fs, chunk_full, rolling);
    for (std::int32_t k = k0 + 4 * quads; k < k1; ++k) chunk_full[full_count++] = k;
    for (std::int32_t e = 0; e < full_count; ++e) {
      const std::int32_t k = chunk_full[e];
      PairForce f;
      if (!contact_force<kDamped>(law, view, ci[k], cj[k], kDamped ? damping[k] : 0.0, state[k], gap0[k], dt,
                                  f, tally)) {
        f = PairForce{};  // at rest: no force
      }
      chunk_fx[k - k0] = f.fx;
      chunk_fy[k - k0] = f.fy;
      chunk_fs[k - k0] = f.fs;
      if constexpr (kRolling) chunk_m[k - k0] = cfm[k] = f.m;
      cfn[k] = f.fn;
      cfs[k] = f.fs;
    }
    sum_chunk<kFast, kRolling>({chunk_fx, chunk_fy, chunk_fs, chunk_m, k0}, ib, cj, fx, fy, tq, mq, cfm, i,
                               next);
    i = next;
  }
  breaks.broken_tension += tally.broken_tension;
  breaks.broken_shear += tally.broken_shear;
  breaks.crushed += tally.crushed;
  return i;
}
#endif
}  // namespace bondlab::dem::engine_detail
