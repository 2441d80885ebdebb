#pragma once
// One contact of the engine's list, scalar: the engine's side of the law's interface. The step's
// walks (step.cpp) and the AVX2 kernel's fallback for the contacts it leaves to the full law
// (contact_kernel_avx2.hpp) call it.

#include <cmath>
#include <cstdint>

#include "effect_laws.hpp"
#include "engine_internal.hpp"

namespace bondlab::dem::engine_detail {

// The discs' arrays as the contact code reads them.
struct DiscView {
  const double *x, *y, *vx, *vy, *w, *r;
};

// The force of one contact on j (i gets the opposite), with its normal and shear parts.
struct PairForce {
  double fx = 0.0, fy = 0.0, fn = 0.0, fs = 0.0;
  double m = 0.0;  // the rolling moment: +m on i, −m on j (laws with effects; the base law has none)
};

// Contact (i, j): the engine's side of the law's interface. From the discs it derives the
// contact's kinematics (normal n from i to j, overlap, relative tangential displacement over the
// step), hands the law the increments (ContactKinematics) and turns the forces it returns into
// the force on j: fn along n, −fs along t = (−n_y, n_x). `damping` is the pair's viscous
// coefficient (kDamped). Returns false when the law rests the open contact (zero force).
template <bool kDamped, class Law>
inline bool contact_force(const Law& law, const DiscView& d, std::int32_t i, std::int32_t j, double damping,
                          typename Law::State& s, double& gap0, double dt, PairForce& out,
                          BondBreaks& breaks) {
  const double dx = d.x[j] - d.x[i], dy = d.y[j] - d.y[i];
  const double d2 = dx * dx + dy * dy;
  const double rs = d.r[i] + d.r[j];
  if (s.status != cl::BondStatus::intact && d2 >= rs * rs) {
    // Open and without a bond: the law returns no force and resets the springs (so that the state
    // does not depend on when the list was built), unless an effect acts across the gap. The base
    // law and the fast laws do not look at the opening, so their open contacts cost no square root.
    const double u_n = LawTraits<Law>::kOpening ? rs - std::sqrt(d2) : 0.0;
    if (law.rests_open(s, u_n)) return false;
  }
  const double dist = std::sqrt(d2);
  const double inv_d = 1.0 / dist;
  const double nx = dx * inv_d, ny = dy * inv_d;
  const double overlap = rs - dist;
  const bool was_intact = s.status == cl::BondStatus::intact;
  const double target = was_intact ? overlap - gap0 : overlap;
  const double dvx = d.vx[j] - d.vx[i], dvy = d.vy[j] - d.vy[i];
  const double vt = -dvx * ny + dvy * nx - (d.w[i] * d.r[i] + d.w[j] * d.r[j]);
  cl::ContactKinematics kinematics{target - s.u_n, vt * dt};
  if constexpr (LawTraits<Law>::kRolling) {
    // The rolling direction: the relative rotation over the step and the contact's size.
    kinematics.dtheta = (d.w[j] - d.w[i]) * dt;
    kinematics.mean_radius = 0.5 * rs;
  }
  const cl::ContactForces f = law.update(s, kinematics);
  if (was_intact && s.status != cl::BondStatus::intact) [[unlikely]] {
    breaks.broken_tension += s.status == cl::BondStatus::broken_tension;
    breaks.broken_shear += s.status == cl::BondStatus::broken_shear;
    breaks.crushed += s.status == cl::BondStatus::crushed;
    gap0 = 0.0;
  }
  double fn = f.f_n;
  if constexpr (kDamped) {
    if (overlap > 0.0 || s.status == cl::BondStatus::intact) fn += damping * -(dvx * nx + dvy * ny);
  }
  out.fn = fn;
  out.fs = f.f_s;
  if constexpr (!Law::kBase) out.m = f.moment;
  out.fx = fn * nx + f.f_s * ny;
  out.fy = fn * ny - f.f_s * nx;
  return true;
}

}  // namespace bondlab::dem::engine_detail
