#include "bondlab/dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

namespace {
// sign(v) with sign(±0) = 0, so a disc at rest receives no damping force.
// Below this many items a loop runs on one thread: fork/join costs more than it saves.
constexpr std::int64_t kParallelMinimum = 2048;
inline double sign_of(double v) noexcept { return static_cast<double>((v > 0.0) - (v < 0.0)); }
inline std::int64_t pair_key(std::int32_t i, std::int32_t j) noexcept {
  return (static_cast<std::int64_t>(i) << 32) | static_cast<std::int64_t>(static_cast<std::uint32_t>(j));
}
template <class T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

double critical_time_step(double min_mass, double k_n, double k_s, double k_wall) {
  const double omega2 = std::max({2.0 * k_n, 6.0 * k_s, k_wall}) / min_mass;
  return 2.0 / std::sqrt(omega2);
}

Engine::Engine(Particles particles, Walls walls, const cl::BondLaw& law, EngineSettings settings)
    : p_(std::move(particles)), walls_(walls), law_(law), s_(settings) {
  if (!(s_.skin > 0.0)) throw std::invalid_argument("the Verlet skin must be positive");
  if (!(s_.local_damping >= 0.0 && s_.local_damping < 1.0)) {
    throw std::invalid_argument("local damping must lie in [0, 1)");
  }
  if (!(s_.contact_damping >= 0.0)) throw std::invalid_argument("contact damping must be >= 0");
  if (!(s_.thickness > 0.0)) throw std::invalid_argument("the disc thickness must be positive");
  const auto& lp = law_.parameters();
  k_wall_ = s_.wall_k_n > 0.0 ? s_.wall_k_n : lp.k_c;
  double min_mass = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] > 0.0) min_mass = std::min(min_mass, 1.0 / p_.inv_mass[a]);
  }
  if (!std::isfinite(min_mass)) min_mass = 1.0;  // nothing moves freely: any step is stable
  dt_crit_ = dem::critical_time_step(min_mass, std::max(lp.k_t, lp.k_c), lp.k_s, k_wall_);
  if (s_.time_step > 0.0) {
    if (s_.time_step > dt_crit_) {
      std::ostringstream message;
      message << "time step " << s_.time_step << " s exceeds the critical time step " << dt_crit_
              << " s (2/omega_max of the smallest disc, k_n " << std::max(lp.k_t, lp.k_c) << " N/m, k_s "
              << lp.k_s << " N/m); use at most " << s_.time_step_safety * dt_crit_ << " s";
      throw std::invalid_argument(message.str());
    }
    dt_ = s_.time_step;
  } else {
    if (!(s_.time_step_safety > 0.0 && s_.time_step_safety <= 1.0)) {
      throw std::invalid_argument("time step safety factor must lie in (0, 1]");
    }
    dt_ = s_.time_step_safety * dt_crit_;
  }
  const std::size_t n = p_.size();
  fwx_.assign(n, 0.0);
  fwy_.assign(n, 0.0);
  fx_.assign(n, 0.0);
  fy_.assign(n, 0.0);
  tq_.assign(n, 0.0);
  build_list();
}

void Engine::build_list() {
  const auto n = static_cast<std::int32_t>(p_.size());
  ++builds_;
  x_ref_ = p_.x;
  y_ref_ = p_.y;
  wall_ref_ = walls_.pos;
  new_i_.clear();
  new_j_.clear();
  new_state_.clear();
  new_gap0_.clear();
  if (n > 0) {
    double xmin = p_.x[0], xmax = p_.x[0], ymin = p_.y[0], ymax = p_.y[0], rmax = 0.0;
    for (std::int32_t a = 0; a < n; ++a) {
      xmin = std::min(xmin, p_.x[a]);
      xmax = std::max(xmax, p_.x[a]);
      ymin = std::min(ymin, p_.y[a]);
      ymax = std::max(ymax, p_.y[a]);
      rmax = std::max(rmax, p_.r[a]);
    }
    // A cell is at least one cutoff wide, so every candidate lies in the 3×3 cells around a disc;
    // the grid is coarsened for dilute clouds so that it never has many more cells than discs.
    double cell = 2.0 * rmax + s_.skin;
    const double extent_x = xmax - xmin, extent_y = ymax - ymin;
    while ((extent_x / cell + 1.0) * (extent_y / cell + 1.0) > 4.0 * n + 16.0) cell *= 1.5;
    const int nx = static_cast<int>(extent_x / cell) + 1;
    const int ny = static_cast<int>(extent_y / cell) + 1;
    const auto cell_of = [&](std::int32_t a, int& cx, int& cy) {
      cx = std::min(nx - 1, static_cast<int>((p_.x[a] - xmin) / cell));
      cy = std::min(ny - 1, static_cast<int>((p_.y[a] - ymin) / cell));
    };
    cell_start_.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
    cell_items_.resize(n);
    for (std::int32_t a = 0; a < n; ++a) {
      int cx, cy;
      cell_of(a, cx, cy);
      ++cell_start_[static_cast<std::size_t>(cy) * nx + cx + 1];
    }
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    scratch_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::int32_t a = 0; a < n; ++a) {  // ascending a within each cell
      int cx, cy;
      cell_of(a, cx, cy);
      cell_items_[scratch_[static_cast<std::size_t>(cy) * nx + cx]++] = a;
    }

    // Candidates (i, j > i) in (i, j) order, merged on the fly with the old list (also sorted) so
    // that pairs present in both keep their history; pairs with a bond history (intact, broken or
    // crushed) are always kept, so a broken bond stays broken when its discs meet again.
    std::size_t old = 0;
    const std::size_t old_size = ci_.size();
    const auto fresh = law_.unbonded_state(0.0);
    const auto emit_old_until = [&](std::int64_t key) {
      while (old < old_size && pair_key(ci_[old], cj_[old]) < key) {
        if (state_[old].status != cl::BondStatus::unbonded) {
          new_i_.push_back(ci_[old]);
          new_j_.push_back(cj_[old]);
          new_state_.push_back(state_[old]);
          new_gap0_.push_back(gap0_[old]);
        }
        ++old;
      }
    };
    for (std::int32_t i = 0; i < n; ++i) {
      int cx, cy;
      cell_of(i, cx, cy);
      scratch_.clear();
      const double xi = p_.x[i], yi = p_.y[i], ri = p_.r[i] + s_.skin;
      for (int gy = std::max(0, cy - 1); gy <= std::min(ny - 1, cy + 1); ++gy) {
        for (int gx = std::max(0, cx - 1); gx <= std::min(nx - 1, cx + 1); ++gx) {
          const std::size_t c = static_cast<std::size_t>(gy) * nx + gx;
          for (std::int32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
            const std::int32_t j = cell_items_[q];
            if (j <= i) continue;
            const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, cut = ri + p_.r[j];
            if (dx * dx + dy * dy < cut * cut) scratch_.push_back(j);
          }
        }
      }
      std::sort(scratch_.begin(), scratch_.end());
      for (const std::int32_t j : scratch_) {
        const std::int64_t key = pair_key(i, j);
        emit_old_until(key);
        new_i_.push_back(i);
        new_j_.push_back(j);
        if (old < old_size && pair_key(ci_[old], cj_[old]) == key) {
          new_state_.push_back(state_[old]);
          new_gap0_.push_back(gap0_[old]);
          ++old;
        } else {
          new_state_.push_back(fresh);
          new_gap0_.push_back(0.0);
        }
      }
    }
    emit_old_until(std::numeric_limits<std::int64_t>::max());
  }
  ci_.swap(new_i_);
  cj_.swap(new_j_);
  state_.swap(new_state_);
  gap0_.swap(new_gap0_);
  const std::size_t m = ci_.size();
  // Normal viscous damping coefficient of each pair, 2β√(k_n m_eff): constant between builds.
  damping_.assign(s_.contact_damping > 0.0 ? m : 0, 0.0);
  if (s_.contact_damping > 0.0) {
    const double k_n = std::max(law_.parameters().k_t, law_.parameters().k_c);
    for (std::size_t k = 0; k < m; ++k) {
      const double inv_sum = p_.inv_mass[ci_[k]] + p_.inv_mass[cj_[k]];
      damping_[k] = inv_sum > 0.0 ? 2.0 * s_.contact_damping * std::sqrt(k_n / inv_sum) : 0.0;
    }
  }
  cfx_.assign(m, 0.0);
  cfy_.assign(m, 0.0);
  cfs_.assign(m, 0.0);
  cfn_.assign(m, 0.0);

  // Disc -> contacts: as i, a range of the sorted list; as j, a CSR index in list order.
  i_begin_.assign(static_cast<std::size_t>(n) + 1, 0);
  j_begin_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::size_t k = 0; k < m; ++k) {
    ++i_begin_[ci_[k] + 1];
    ++j_begin_[cj_[k] + 1];
  }
  for (std::int32_t a = 0; a < n; ++a) {
    i_begin_[a + 1] += i_begin_[a];
    j_begin_[a + 1] += j_begin_[a];
  }
  j_index_.resize(m);
  scratch_.assign(j_begin_.begin(), j_begin_.end() - 1);
  for (std::size_t k = 0; k < m; ++k) j_index_[scratch_[cj_[k]]++] = static_cast<std::int32_t>(k);

  // Discs that may reach a wall before the next build.
  for (int w = 0; w < 4; ++w) near_wall_[w].clear();
  std::fill(fwx_.begin(), fwx_.end(), 0.0);
  std::fill(fwy_.begin(), fwy_.end(), 0.0);
  if (walls_.active) {
    for (std::int32_t a = 0; a < n; ++a) {
      const double reach = p_.r[a] + s_.skin;
      if (p_.x[a] - walls_.pos[kLeft] < reach) near_wall_[kLeft].push_back(a);
      if (walls_.pos[kRight] - p_.x[a] < reach) near_wall_[kRight].push_back(a);
      if (p_.y[a] - walls_.pos[kBottom] < reach) near_wall_[kBottom].push_back(a);
      if (walls_.pos[kTop] - p_.y[a] < reach) near_wall_[kTop].push_back(a);
    }
  }
}

void Engine::wall_forces() {
  for (int w = 0; w < 4; ++w) {
    for (const std::int32_t a : near_wall_[w]) {
      fwx_[a] = 0.0;
      fwy_[a] = 0.0;
    }
  }
  walls_.force = {0.0, 0.0, 0.0, 0.0};
  walls_.contacts = {0, 0, 0, 0};
  if (!walls_.active) return;
  const double k = k_wall_;
  const double beta = s_.contact_damping;
  for (int w = 0; w < 4; ++w) {
    const bool vertical = w <= kRight;  // left/right walls push along x
    const double out = outward(w);
    double total = 0.0;
    int touching = 0;
    for (const std::int32_t a : near_wall_[w]) {
      const double c = vertical ? p_.x[a] : p_.y[a];
      // Penetration of the disc beyond the wall plane.
      const double pen = out * (c - walls_.pos[w]) + p_.r[a];
      if (pen <= 0.0) continue;
      double f = k * pen;
      if (beta > 0.0 && p_.inv_mass[a] > 0.0) {
        const double v = vertical ? p_.vx[a] : p_.vy[a];
        const double approach = out * (v - walls_.vel[w]);
        f += 2.0 * beta * std::sqrt(k / p_.inv_mass[a]) * approach;
      }
      (vertical ? fwx_[a] : fwy_[a]) -= out * f;
      total += f;
      ++touching;
    }
    walls_.force[w] = total;
    walls_.contacts[w] = touching;
  }
}

// Force on j from contact k (i gets the opposite): fn along n (from i to j), −fs along
// t = (−n_y, n_x). Returns false when the pair is open and has no bond (zero force).
template <bool kDamped>
inline bool pair_force(const cl::BondLaw& law, std::int64_t k, const std::int32_t* ci, const std::int32_t* cj,
                       const double* x, const double* y, const double* vx, const double* vy, const double* w,
                       const double* r, const double* damping, cl::BondState* state, double* gap0, double dt,
                       double& fx, double& fy, double& fn, double& fs, std::int64_t& bt, std::int64_t& bs,
                       std::int64_t& cr) {
  const std::int32_t i = ci[k], j = cj[k];
  const double dx = x[j] - x[i], dy = y[j] - y[i];
  const double d2 = dx * dx + dy * dy;
  const double rs = r[i] + r[j];
  cl::BondState& s = state[k];
  if (s.status != cl::BondStatus::intact && d2 >= rs * rs) {
    // Open and without a bond: the law would return zero forces and reset the spring. Both
    // history values are reset so that the state does not depend on when the list was built.
    if (s.u_n != 0.0 || s.f_s != 0.0) {
      s.u_n = 0.0;
      s.f_s = 0.0;
    }
    return false;
  }
  const double d = std::sqrt(d2);
  const double inv_d = 1.0 / d;
  const double nx = dx * inv_d, ny = dy * inv_d;
  const double overlap = rs - d;
  const bool was_intact = s.status == cl::BondStatus::intact;
  const double target = was_intact ? overlap - gap0[k] : overlap;
  const double dvx = vx[j] - vx[i], dvy = vy[j] - vy[i];
  const double vt = -dvx * ny + dvy * nx - (w[i] * r[i] + w[j] * r[j]);
  const cl::ContactForces f = law.update(s, target - s.u_n, vt * dt);
  if (was_intact && s.status != cl::BondStatus::intact) [[unlikely]] {
    bt += s.status == cl::BondStatus::broken_tension;
    bs += s.status == cl::BondStatus::broken_shear;
    cr += s.status == cl::BondStatus::crushed;
    gap0[k] = 0.0;
  }
  fn = f.f_n;
  if constexpr (kDamped) {
    if (overlap > 0.0 || s.status == cl::BondStatus::intact) fn += damping[k] * -(dvx * nx + dvy * ny);
  }
  fs = f.f_s;
  fx = fn * nx + fs * ny;
  fy = fn * ny - fs * nx;
  return true;
}

template <bool kDamped>
void Engine::contact_forces_impl() {
  const cl::BondLaw law = law_;  // local copy: the update inlines against registers
  const std::int64_t m = static_cast<std::int64_t>(ci_.size());
  const auto n = static_cast<std::int64_t>(p_.size());
  const double dt = dt_;
  const std::int32_t* ci = ci_.data();
  const std::int32_t* cj = cj_.data();
  const double* x = p_.x.data();
  const double* y = p_.y.data();
  const double* vx = p_.vx.data();
  const double* vy = p_.vy.data();
  const double* w = p_.omega.data();
  const double* r = p_.r.data();
  const double* damping = damping_.data();
  cl::BondState* state = state_.data();
  double* gap0 = gap0_.data();
  double* cfs = cfs_.data();
  double* cfn = cfn_.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = tq_.data();
  std::int64_t bt = 0, bs = 0, cr = 0;
  // Start each disc's sum from its wall force (the two paths add in the same order).
  std::copy(fwx_.begin(), fwx_.end(), fx_.begin());
  std::copy(fwy_.begin(), fwy_.end(), fy_.begin());
  std::fill(tq_.begin(), tq_.end(), 0.0);
#ifdef _OPENMP
  const bool parallel = m >= kParallelMinimum && omp_get_max_threads() > 1;
#else
  const bool parallel = false;
#endif
  if (!parallel) {
    // One pass: each contact adds its force to both discs. The list is sorted by i, so disc i's
    // own contacts are a block whose sum stays in registers; the contacts where disc a is j come
    // earlier in the list (their i < a). Disc a thus receives its j-contacts first, then its
    // i-contacts, in list order: exactly the order of the two-pass gather below, so both paths
    // give bit-identical sums.
    const std::int32_t* ib = i_begin_.data();
    for (std::int64_t i = 0; i < n; ++i) {
      double sx = fx[i], sy = fy[i], st = tq[i];
      for (std::int64_t k = ib[i]; k < ib[i + 1]; ++k) {
        double fkx, fky, fkn, fks;
        if (!pair_force<kDamped>(law, k, ci, cj, x, y, vx, vy, w, r, damping, state, gap0, dt, fkx, fky, fkn,
                                 fks, bt, bs, cr)) {
          if (cfn[k] != 0.0 || cfs[k] != 0.0) cfn[k] = cfs[k] = 0.0;
          continue;
        }
        const std::int32_t j = cj[k];
        sx -= fkx;
        sy -= fky;
        st += fks;
        fx[j] += fkx;
        fy[j] += fky;
        tq[j] += fks;
        cfn[k] = fkn;
        cfs[k] = fks;
      }
      fx[i] = sx;
      fy[i] = sy;
      tq[i] = st;
    }
  } else {
    double* cfx = cfx_.data();
    double* cfy = cfy_.data();
#pragma omp parallel for schedule(static) reduction(+ : bt, bs, cr)
    for (std::int64_t k = 0; k < m; ++k) {
      double fkx = 0.0, fky = 0.0, fkn = 0.0, fks = 0.0;
      pair_force<kDamped>(law, k, ci, cj, x, y, vx, vy, w, r, damping, state, gap0, dt, fkx, fky, fkn, fks,
                          bt, bs, cr);
      cfx[k] = fkx;
      cfy[k] = fky;
      cfn[k] = fkn;
      cfs[k] = fks;
    }
    gather_pending_ = true;  // integrate() sums the stored forces per disc
  }
  broken_tension_ += bt;
  broken_shear_ += bs;
  crushed_ += cr;
}

void Engine::contact_forces() {
  if (s_.contact_damping > 0.0)
    contact_forces_impl<true>();
  else
    contact_forces_impl<false>();
}

template <bool kLocalDamping, bool kGravity>
void Engine::integrate_impl() {
  const auto n = static_cast<std::int64_t>(p_.size());
  const double dt = dt_;
  const double alpha = s_.local_damping;
  const double g = s_.gravity_y;
  double* x = p_.x.data();
  double* y = p_.y.data();
  double* vx = p_.vx.data();
  double* vy = p_.vy.data();
  double* th = p_.theta.data();
  double* w = p_.omega.data();
  const double* r = p_.r.data();
  const double* im = p_.inv_mass.data();
  const double* ii = p_.inv_inertia.data();
  const double* xr = x_ref_.data();
  const double* yr = y_ref_.data();
  double* fxa = fx_.data();
  double* fya = fy_.data();
  double* tq = tq_.data();
  // After the parallel contact pass each disc gathers its contacts' forces here, in the order of
  // the one-thread pass: contacts where it is j (list order), then those where it is i.
  const bool gather = gather_pending_;
  gather_pending_ = false;
  const std::int32_t* ib = i_begin_.data();
  const std::int32_t* jb = j_begin_.data();
  const std::int32_t* jx = j_index_.data();
  const double* cfx = cfx_.data();
  const double* cfy = cfy_.data();
  const double* cfs = cfs_.data();
  double max_d2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_d2) if (n >= kParallelMinimum)
  for (std::int64_t a = 0; a < n; ++a) {
    double fx = fxa[a], fy = fya[a];
    if (gather) {
      double t = 0.0;
      for (std::int32_t q = jb[a]; q < jb[a + 1]; ++q) {
        const std::int32_t k = jx[q];
        fx += cfx[k];
        fy += cfy[k];
        t += cfs[k];
      }
      for (std::int32_t q = ib[a]; q < ib[a + 1]; ++q) {
        fx -= cfx[q];
        fy -= cfy[q];
        t += cfs[q];
      }
      fxa[a] = fx;  // the net force, kept for the unbalanced-force ratio
      fya[a] = fy;
      tq[a] = t;
    }
    double torque = r[a] * tq[a];
    if constexpr (kGravity) {
      if (im[a] > 0.0) {
        fy += g / im[a];
        fya[a] = fy;  // the net force, kept for the unbalanced-force ratio
      }
    }
    // PFC local damping: a force opposing the velocity of each degree of freedom, proportional
    // to the unbalanced force there; it vanishes in equilibrium and in steady motion.
    if constexpr (kLocalDamping) {
      fx -= alpha * std::fabs(fx) * sign_of(vx[a]);
      fy -= alpha * std::fabs(fy) * sign_of(vy[a]);
      torque -= alpha * std::fabs(torque) * sign_of(w[a]);
    }
    vx[a] += dt * fx * im[a];
    vy[a] += dt * fy * im[a];
    w[a] += dt * torque * ii[a];
    x[a] += dt * vx[a];
    y[a] += dt * vy[a];
    th[a] += dt * w[a];
    const double ex = x[a] - xr[a], ey = y[a] - yr[a];
    max_d2 = std::max(max_d2, ex * ex + ey * ey);
  }
  double wall_move = 0.0;
  for (int wl = 0; wl < 4; ++wl) {
    walls_.pos[wl] += dt * walls_.vel[wl];
    wall_move = std::max(wall_move, std::fabs(walls_.pos[wl] - wall_ref_[wl]));
  }
  const double half = 0.5 * s_.skin;
  if (max_d2 > half * half || (walls_.active && wall_move > half)) build_list();
}

void Engine::integrate() {
  const bool local = s_.local_damping > 0.0, gravity = s_.gravity_y != 0.0;
  if (local && gravity)
    integrate_impl<true, true>();
  else if (local)
    integrate_impl<true, false>();
  else if (gravity)
    integrate_impl<false, true>();
  else
    integrate_impl<false, false>();
}

void Engine::step() {
  wall_forces();
  contact_forces();
  integrate();
  time_ += dt_;
  ++steps_;
}

std::int64_t Engine::bond_contacts(double gap_tolerance) {
  std::int64_t formed = 0;
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    const std::int32_t i = ci_[k], j = cj_[k];
    const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i];
    const double overlap = p_.r[i] + p_.r[j] - std::sqrt(dx * dx + dy * dy);
    if (overlap < -gap_tolerance) continue;
    // The bond keeps the contact's shear force and its compression; across a gap it starts
    // stress-free (reference gap gap0), so bonding itself applies no force.
    auto bonded = law_.bonded_state(std::max(overlap, 0.0));
    if (bonded.status != cl::BondStatus::intact) {
      state_[k].status = bonded.status;
      continue;
    }
    bonded.f_s = overlap > 0.0 ? state_[k].f_s : 0.0;
    state_[k] = bonded;
    gap0_[k] = std::min(overlap, 0.0);
    ++formed;
  }
  formed_ += formed;
  return formed;
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] > 0.0) e += 0.5 * (p_.vx[a] * p_.vx[a] + p_.vy[a] * p_.vy[a]) / p_.inv_mass[a];
    if (p_.inv_inertia[a] > 0.0) e += 0.5 * p_.omega[a] * p_.omega[a] / p_.inv_inertia[a];
  }
  return e;
}

double Engine::unbalanced_force_ratio() const {
  double net = 0.0, contact = 0.0;
  std::int64_t free = 0, touching = 0;
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] <= 0.0) continue;
    net += std::hypot(fx_[a], fy_[a]);
    ++free;
  }
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    if (cfn_[k] == 0.0 && cfs_[k] == 0.0) continue;
    contact += std::hypot(cfn_[k], cfs_[k]);
    ++touching;
  }
  for (int w = 0; w < 4; ++w) {
    contact += walls_.force[w];
    touching += walls_.contacts[w];
  }
  if (touching == 0 || contact <= 0.0) return net > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  return (net / static_cast<double>(std::max<std::int64_t>(free, 1))) /
         (contact / static_cast<double>(touching));
}

std::int64_t Engine::disc_contacts() const {
  std::int64_t count = 0;
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    const std::int32_t i = ci_[k], j = cj_[k];
    const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i], rs = p_.r[i] + p_.r[j];
    count += (dx * dx + dy * dy < rs * rs) || state_[k].status == cl::BondStatus::intact;
  }
  return count;
}

double Engine::coordination_number() const {
  return p_.size() == 0 ? 0.0 : 2.0 * static_cast<double>(disc_contacts()) / static_cast<double>(p_.size());
}

BondCounts Engine::bond_counts() const {
  BondCounts c;
  c.formed = formed_;
  c.broken_tension = broken_tension_;
  c.broken_shear = broken_shear_;
  c.crushed = crushed_;
  for (const auto& s : state_) c.intact += s.status == cl::BondStatus::intact;
  return c;
}

double Engine::elastic_energy() const {
  const auto& lp = law_.parameters();
  double e = 0.0;
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    const auto& s = state_[k];
    const bool loaded = s.u_n > 0.0 || s.status == cl::BondStatus::intact;
    if (!loaded || (cfn_[k] == 0.0 && cfs_[k] == 0.0)) continue;
    const double kn = s.u_n >= 0.0 ? lp.k_c : lp.k_t;
    e += 0.5 * kn * s.u_n * s.u_n + 0.5 * s.f_s * s.f_s / lp.k_s;
  }
  if (walls_.active) {
    for (int w = 0; w < 4; ++w) {
      const bool vertical = w <= kRight;
      for (const std::int32_t a : near_wall_[w]) {
        const double c = vertical ? p_.x[a] : p_.y[a];
        const double pen = outward(w) * (c - walls_.pos[w]) + p_.r[a];
        if (pen > 0.0) e += 0.5 * k_wall_ * pen * pen;
      }
    }
  }
  return e;
}

std::size_t Engine::memory_bytes() const {
  std::size_t b = bytes(p_.x) + bytes(p_.y) + bytes(p_.vx) + bytes(p_.vy) + bytes(p_.theta) +
                  bytes(p_.omega) + bytes(p_.r) + bytes(p_.inv_mass) + bytes(p_.inv_inertia);
  b += bytes(ci_) + bytes(cj_) + bytes(state_) + bytes(gap0_) + bytes(damping_) + bytes(cfx_) + bytes(cfy_) +
       bytes(cfs_) + bytes(cfn_) + bytes(i_begin_) + bytes(j_begin_) + bytes(j_index_);
  for (const auto& v : near_wall_) b += bytes(v);
  b += bytes(fwx_) + bytes(fwy_) + bytes(fx_) + bytes(fy_) + bytes(tq_) + bytes(x_ref_) + bytes(y_ref_);
  b += bytes(cell_start_) + bytes(cell_items_) + bytes(scratch_) + bytes(new_i_) + bytes(new_j_) +
       bytes(new_state_) + bytes(new_gap0_);
  return b + sizeof(*this);
}

std::vector<ContactRecord> Engine::contact_records() const {
  std::vector<ContactRecord> out;
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    const bool history = state_[k].status != cl::BondStatus::unbonded;
    if (!history && cfn_[k] == 0.0 && cfs_[k] == 0.0 && state_[k].u_n <= 0.0) continue;
    out.push_back({ci_[k], cj_[k], state_[k], gap0_[k], cfn_[k], cfs_[k]});
  }
  return out;
}

void Engine::restore(const std::vector<ContactRecord>& records, const BondCounts& counts, double time,
                     std::int64_t steps) {
  ci_.clear();
  cj_.clear();
  state_.clear();
  gap0_.clear();
  for (const auto& c : records) {
    ci_.push_back(c.i);
    cj_.push_back(c.j);
    state_.push_back(c.state);
    gap0_.push_back(c.gap0);
  }
  // Records come in list order and the build merges them as the previous list, so they must be
  // strictly increasing in (i, j). Unbonded records touch, hence lie within the cutoff, and the
  // build finds them again; bond histories are kept whatever the distance.
  for (std::size_t k = 1; k < ci_.size(); ++k) {
    if (pair_key(ci_[k - 1], cj_[k - 1]) >= pair_key(ci_[k], cj_[k])) {
      throw std::invalid_argument("saved contacts are not in strictly increasing (i, j) order");
    }
  }
  formed_ = counts.formed;
  broken_tension_ = counts.broken_tension;
  broken_shear_ = counts.broken_shear;
  crushed_ = counts.crushed;
  time_ = time;
  steps_ = steps;
  build_list();
  // Last forces are part of the record so that diagnostics before the first step are right.
  std::size_t r = 0;
  for (std::size_t k = 0; k < ci_.size() && r < records.size(); ++k) {
    if (ci_[k] == records[r].i && cj_[k] == records[r].j) {
      cfn_[k] = records[r].f_n;
      cfs_[k] = records[r].f_s;
      ++r;
    }
  }
}

}  // namespace bondlab::dem
