#pragma once
// Leapfrog integration of a range's discs (step.cpp), with PFC's local damping about the walls'
// affine field and gravity: one loop written for the vectoriser, a baseline and an AVX2 build.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine_internal.hpp"

namespace bondlab::dem::engine_detail {

// No trapping math in the integration loop (integrate_body): GCC then selects a disc's weight
// rather than branching on it, and the loop vectorises; no operation rounds differently for it.
// (Clang has no such attribute and needs none.) A function it calls must carry it too, or it is
// not inlined there.
#if defined(__GNUC__) && !defined(__clang__)
#define BONDLAB_DEM_INTEGRATION_MATH gnu::optimize("no-trapping-math")
#else
#define BONDLAB_DEM_INTEGRATION_MATH
#endif
// sign(v) with sign(±0) = 0, so a disc at rest receives no damping force.
[[gnu::always_inline, BONDLAB_DEM_INTEGRATION_MATH]] inline double sign_of(double v) noexcept {
  return static_cast<double>((v > 0.0) - (v < 0.0));
}

// What the integration of a range reads and writes (advance_impl's arrays and constants).
struct DiscIntegration {
  double *x, *y, *vx, *vy, *th, *w, *fy;
  const double *fx, *tq, *r, *im, *ii, *x_ref, *y_ref;
  const double* mq;  // the contact moments' sum on each disc (kMoment)
  double dt, alpha, gravity, affine_x0, affine_gx, affine_y0, affine_gy;
  bool prefetch;  // a bed too large for the cache
};

// Leapfrog over discs [begin, end) (no other range reads them now); returns the largest squared
// displacement since the list build. Written for the vectoriser (omp simd: the arrays do not
// overlap); a lane rounds as a scalar register does, and max is exact, so the result is the
// same bit for bit however many lanes run.
// No trapping math here (BONDLAB_DEM_INTEGRATION_MATH): the weight g·m (g/(1/m)) is computed for
// every disc and selected, so that the loop has no branch; under -ftrapping-math the compiler may
// not divide where the source does not (a disc held fixed has 1/m = 0).
template <bool kLocalDamping, bool kGravity, bool kMoment>
[[gnu::always_inline, BONDLAB_DEM_INTEGRATION_MATH]] inline double integrate_body(const DiscIntegration& d,
                                                                                  std::int32_t begin,
                                                                                  std::int32_t end) {
  double *x = d.x, *y = d.y, *vx = d.vx, *vy = d.vy, *th = d.th, *w = d.w, *fy = d.fy;
  const double *fx = d.fx, *tq = d.tq, *r = d.r, *im = d.im, *ii = d.ii, *xr = d.x_ref, *yr = d.y_ref;
  [[maybe_unused]] const double* mq = d.mq;
  const double step = d.dt, alpha = d.alpha, gravity = d.gravity;
  const double affine_x0 = d.affine_x0, affine_gx = d.affine_gx, affine_y0 = d.affine_y0,
               affine_gy = d.affine_gy;
  double max_d2 = 0.0;
  constexpr std::int32_t kChunk = 64, kAhead = 128;
  for (std::int32_t chunk = begin; chunk < end; chunk += kChunk) {
    const std::int32_t chunk_end = std::min(end, chunk + kChunk);
    if (d.prefetch) {
      for (std::int32_t a = chunk + kAhead; a < chunk_end + kAhead; a += 8) {
        prefetch(th, a);
        prefetch(im, a);
        prefetch(ii, a);
        prefetch(xr, a);
        prefetch(yr, a);
      }
    }
#pragma omp simd reduction(max : max_d2)
    for (std::int32_t i = chunk; i < chunk_end; ++i) {
      double sx = fx[i], sy = fy[i];
      double torque = r[i] * tq[i];
      if constexpr (kMoment) torque += mq[i];  // the rolling moments of laws with effects
      if constexpr (kGravity) {
        sy = im[i] > 0.0 ? sy + gravity / im[i] : sy;  // a disc held fixed (1/m = 0) has no weight
        fy[i] = sy;                                    // the net force, kept for the unbalanced-force ratio
      }
      // PFC local damping: a force opposing the velocity of each degree of freedom (relative to
      // the walls' affine field), proportional to the unbalanced force there; it vanishes in
      // equilibrium and in steady motion.
      if constexpr (kLocalDamping) {
        sx -= alpha * std::fabs(sx) * sign_of(vx[i] - (affine_x0 + affine_gx * x[i]));
        sy -= alpha * std::fabs(sy) * sign_of(vy[i] - (affine_y0 + affine_gy * y[i]));
        torque -= alpha * std::fabs(torque) * sign_of(w[i]);
      }
      vx[i] += step * sx * im[i];
      vy[i] += step * sy * im[i];
      w[i] += step * torque * ii[i];
      x[i] += step * vx[i];
      y[i] += step * vy[i];
      th[i] += step * w[i];
      const double ex = x[i] - xr[i], ey = y[i] - yr[i];
      const double d2 = ex * ex + ey * ey;
      max_d2 = max_d2 < d2 ? d2 : max_d2;
    }
  }
  return max_d2;
}
template <bool kLocalDamping, bool kGravity, bool kMoment>
[[gnu::noinline, BONDLAB_DEM_INTEGRATION_MATH]] double integrate(const DiscIntegration& d, std::int32_t begin,
                                                                 std::int32_t end) {
  return integrate_body<kLocalDamping, kGravity, kMoment>(d, begin, end);
}
#ifdef BONDLAB_DEM_AVX2
template <bool kLocalDamping, bool kGravity, bool kMoment>
[[gnu::noinline, BONDLAB_DEM_INTEGRATION_MATH]] __attribute__((target("avx2"))) double integrate_avx2(
    const DiscIntegration& d, std::int32_t begin, std::int32_t end) {
  return integrate_body<kLocalDamping, kGravity, kMoment>(d, begin, end);
}
#endif
}  // namespace bondlab::dem::engine_detail
