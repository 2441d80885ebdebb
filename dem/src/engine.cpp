#include "bondlab/dem/engine.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define BONDLAB_DEM_AVX2 1
#include <immintrin.h>
#endif

#ifdef _OPENMP
#include <omp.h>
#else
// Without OpenMP the engine runs one range on the calling thread.
inline int omp_get_max_threads() { return 1; }
inline int omp_get_thread_num() { return 0; }
inline int omp_get_num_threads() { return 1; }
#endif

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

namespace {
// Below this many items a loop runs on one thread: fork/join costs more than it saves.
constexpr std::int64_t kParallelMinimum = 2048;
inline double now_seconds() noexcept {
#ifdef _OPENMP
  return omp_get_wtime();
#else
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
#endif
}
// The work of discs 0..a−1 in a step: their contacts as i (the law) plus their integration,
// worth about half a contact each. i_begin is the list's start index of each disc's contacts.
inline double work_before(const std::int32_t* i_begin, std::int32_t a) noexcept {
  return static_cast<double>(i_begin[a]) + 0.5 * static_cast<double>(a);
}
// Steps between two updates of the threads' work shares from their measured times.
constexpr int kBalanceSteps = 200;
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
// Dashpot coefficient 2β√(k_wall·m) of a free disc against a wall [N·s/m] (1/m = inv_mass > 0).
inline double wall_dashpot(double beta, double k_wall, double inv_mass) noexcept {
  return 2.0 * beta * std::sqrt(k_wall / inv_mass);
}
inline std::int64_t pair_key(std::int32_t i, std::int32_t j) noexcept {
  return (static_cast<std::int64_t>(i) << 32) | static_cast<std::int64_t>(static_cast<std::uint32_t>(j));
}
template <class T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

bool Engine::simd_contacts_active() const noexcept {
#ifdef BONDLAB_DEM_AVX2
  static const bool has_avx2 = __builtin_cpu_supports("avx2");  // the CPU does not change under a run
  return s_.simd_contacts && has_avx2;
#else
  return false;
#endif
}

double critical_time_step(double min_mass, double k_n, double k_s, double k_wall) {
  const double omega2 = std::max({2.0 * k_n, 6.0 * k_s, k_wall}) / min_mass;
  return 2.0 / std::sqrt(omega2);
}

namespace {
// A contact's state to and from its record form (ExtendedState, a superset of every law's State).
template <class State>
cl::ExtendedState to_record(const State& s) {
  cl::ExtendedState e;
  static_cast<cl::BondState&>(e) = static_cast<const cl::BondState&>(s);
  if constexpr (std::is_same_v<State, cl::ExtendedState>) e = s;
  return e;
}
template <class State>
State from_record(const cl::ExtendedState& e) {
  if constexpr (std::is_same_v<State, cl::ExtendedState>) {
    return e;
  } else {
    return static_cast<const cl::BondState&>(e);  // the base law keeps no further history
  }
}
}  // namespace

template <class F>
decltype(auto) Engine::with_law(F&& f) {
  return std::visit(
      [&](const auto& law) -> decltype(auto) {
        using State = typename std::decay_t<decltype(law)>::State;
        return f(law, std::get<History<State>>(history_));
      },
      law_);
}

template <class F>
decltype(auto) Engine::with_law(F&& f) const {
  return std::visit(
      [&](const auto& law) -> decltype(auto) {
        using State = typename std::decay_t<decltype(law)>::State;
        return f(law, std::get<History<State>>(history_));
      },
      law_);
}

Engine::Engine(Particles particles, Walls walls, const cl::AnyLaw& law, EngineSettings settings)
    : p_(std::move(particles)), walls_(walls), law_(law), s_(settings) {
  if (std::holds_alternative<cl::ExtendedLaw>(law_)) history_ = History<cl::ExtendedState>{};
  if (!(s_.skin > 0.0)) throw std::invalid_argument("the Verlet skin must be positive");
  if (!(s_.local_damping >= 0.0 && s_.local_damping < 1.0)) {
    throw std::invalid_argument("local damping must lie in [0, 1)");
  }
  if (!(s_.contact_damping >= 0.0)) throw std::invalid_argument("contact damping must be >= 0");
  if (!(s_.thickness > 0.0)) throw std::invalid_argument("the disc thickness must be positive");
  const auto& lp = law_parameters();
  k_wall_ = s_.wall_k_n > 0.0 ? s_.wall_k_n : lp.k_c;
  const double k_n = std::visit([](const auto& l) { return l.normal_stiffness(); }, law_);
  const double k_s = std::visit([](const auto& l) { return l.shear_stiffness(); }, law_);
  double min_mass = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] > 0.0) min_mass = std::min(min_mass, 1.0 / p_.inv_mass[a]);
  }
  if (!std::isfinite(min_mass)) min_mass = 1.0;  // nothing moves freely: any step is stable
  dt_crit_ = dem::critical_time_step(min_mass, k_n, k_s, k_wall_);
  if (s_.time_step > 0.0) {
    if (s_.time_step > dt_crit_) {
      std::ostringstream message;
      message << "time step " << s_.time_step << " s exceeds the critical time step " << dt_crit_
              << " s (2/omega_max of the smallest disc, k_n " << k_n << " N/m, k_s " << k_s
              << " N/m); use at most " << s_.time_step_safety * dt_crit_ << " s";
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
  fx_.assign(n, 0.0);
  fy_.assign(n, 0.0);
  tq_.assign(n, 0.0);
  build_list();
}

void Engine::set_law(const cl::AnyLaw& law) {
  // Carry the states over to the new law's State type through the record form (a superset).
  AnyHistory next;
  if (std::holds_alternative<cl::ExtendedLaw>(law)) next = History<cl::ExtendedState>{};
  std::visit(
      [&](auto& to) {
        using To = typename std::decay_t<decltype(to.state)>::value_type;
        with_law([&](const auto&, const auto& from) {
          to.state.reserve(from.state.size());
          for (const auto& s : from.state) to.state.push_back(from_record<To>(to_record(s)));
        });
      },
      next);
  law_ = law;
  history_ = std::move(next);
  build_list();  // the damping coefficients depend on the law's k_n
}

void Engine::build_list() {
  const auto n = static_cast<std::int32_t>(p_.size());
  ++builds_;
  x_ref_ = p_.x;
  y_ref_ = p_.y;
  wall_ref_ = walls_.pos;
  new_i_.clear();
  new_j_.clear();
  new_gap0_.clear();
  if (n == 0) candidates_.clear();  // no blocks: the merge only drops the old list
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

    // The search for candidates runs on all threads, each over a contiguous block of discs i with
    // its own list; the merge below reads the lists in block order, i.e. in (i, j) order.
    // As many threads as the step that called for the build (the tuner's choice), else OpenMP's.
    const int blocks =
        n >= kParallelMinimum ? std::max(1, step_team_ > 0 ? step_team_ : omp_get_max_threads()) : 1;
    candidates_.resize(static_cast<std::size_t>(blocks));
    candidate_count_.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static, 1) num_threads(blocks) if (blocks > 1)
    for (int b = 0; b < blocks; ++b) {
      auto& found = candidates_[b];
      found.clear();
      const auto first = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * b / blocks);
      const auto last = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * (b + 1) / blocks);
      for (std::int32_t i = first; i < last; ++i) {
        int cx, cy;
        cell_of(i, cx, cy);
        const std::size_t start = found.size();
        const double xi = p_.x[i], yi = p_.y[i], ri = p_.r[i] + s_.skin;
        for (int gy = std::max(0, cy - 1); gy <= std::min(ny - 1, cy + 1); ++gy) {
          for (int gx = std::max(0, cx - 1); gx <= std::min(nx - 1, cx + 1); ++gx) {
            const std::size_t c = static_cast<std::size_t>(gy) * nx + gx;
            for (std::int32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
              const std::int32_t j = cell_items_[q];
              if (j <= i) continue;
              const double dx = p_.x[j] - xi, dy = p_.y[j] - yi, cut = ri + p_.r[j];
              if (dx * dx + dy * dy < cut * cut) found.push_back(j);
            }
          }
        }
        std::sort(found.begin() + static_cast<std::ptrdiff_t>(start), found.end());
        candidate_count_[i] = static_cast<std::int32_t>(found.size() - start);
      }
    }
  }
  with_law([&](const auto& law, auto& h) { merge_list(law, h); });
  ci_.swap(new_i_);
  cj_.swap(new_j_);
  gap0_.swap(new_gap0_);
  const std::size_t m = ci_.size();
  // Normal viscous damping coefficient of each pair, 2β√(k_n m_eff): constant between builds.
  damping_.assign(s_.contact_damping > 0.0 ? m : 0, 0.0);
  if (s_.contact_damping > 0.0) {
    const double k_n = std::max(law_parameters().k_t, law_parameters().k_c);
    for (std::size_t k = 0; k < m; ++k) {
      const double inv_sum = p_.inv_mass[ci_[k]] + p_.inv_mass[cj_[k]];
      damping_[k] = inv_sum > 0.0 ? 2.0 * s_.contact_damping * std::sqrt(k_n / inv_sum) : 0.0;
    }
  }
  cfs_.assign(m, 0.0);
  cfn_.assign(m, 0.0);
  intact_in_list_ = count_intact_bonds();

  // Disc -> its contacts as i: a range of the sorted list.
  i_begin_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++i_begin_[ci_[k] + 1];
  for (std::int32_t a = 0; a < n; ++a) i_begin_[a + 1] += i_begin_[a];
  lane_span_ = 0;
  for (std::int32_t a = 0; a < n; ++a) {
    if (i_begin_[a + 1] > i_begin_[a]) lane_span_ = std::max(lane_span_, cj_[i_begin_[a + 1] - 1] - a);
  }
  partitioned_for_ = 0;  // the ranges' cross contacts are those of the old list
  thread_cap_ = 0;

  // Discs that may reach a wall before the next build.
  for (int w = 0; w < 4; ++w) near_wall_[w].clear();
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

template <class Law>
void Engine::merge_list(const Law& law, History<typename Law::State>& h) {
  // Candidates (i, j > i) in (i, j) order, merged with the old list (also sorted) so that pairs
  // present in both keep their history; pairs with a bond history (intact, broken or crushed) are
  // always kept, so a broken bond stays broken when its discs meet again.
  h.new_state.clear();
  std::size_t old = 0;
  const std::size_t old_size = ci_.size();
  const auto fresh = law.unbonded_state(0.0);
  const auto emit_old_until = [&](std::int64_t key) {
    while (old < old_size && pair_key(ci_[old], cj_[old]) < key) {
      if (h.state[old].status != cl::BondStatus::unbonded) {
        new_i_.push_back(ci_[old]);
        new_j_.push_back(cj_[old]);
        h.new_state.push_back(h.state[old]);
        new_gap0_.push_back(gap0_[old]);
      }
      ++old;
    }
  };
  const auto n = static_cast<std::int32_t>(p_.size());
  const auto blocks = static_cast<int>(candidates_.size());  // the search's blocks of discs i
  for (int b = 0; b < blocks; ++b) {
    const std::int32_t* j_of = candidates_[b].data();
    const auto first = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * b / blocks);
    const auto last = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * (b + 1) / blocks);
    for (std::int32_t i = first; i < last; ++i) {
      for (std::int32_t c = 0; c < candidate_count_[i]; ++c) {
        const std::int32_t j = *j_of++;
        const std::int64_t key = pair_key(i, j);
        emit_old_until(key);
        new_i_.push_back(i);
        new_j_.push_back(j);
        if (old < old_size && pair_key(ci_[old], cj_[old]) == key) {
          h.new_state.push_back(h.state[old]);
          new_gap0_.push_back(gap0_[old]);
          ++old;
        } else {
          h.new_state.push_back(fresh);
          new_gap0_.push_back(0.0);
        }
      }
    }
  }
  emit_old_until(std::numeric_limits<std::int64_t>::max());
  h.state.swap(h.new_state);
}

std::int64_t Engine::count_intact_bonds() const {
  return with_law([](const auto&, const auto& h) {
    std::int64_t intact = 0;
    for (const auto& s : h.state) intact += s.status == cl::BondStatus::intact;
    return intact;
  });
}

void Engine::sum_wall_forces() {
  // In list order on one thread, so that the totals do not depend on the thread count.
  walls_.force = {0.0, 0.0, 0.0, 0.0};
  walls_.contacts = {0, 0, 0, 0};
  walls_.damping = {0.0, 0.0, 0.0, 0.0};
  if (!walls_.active) return;
  const double beta = s_.contact_damping;
  for (int w = 0; w < 4; ++w) {
    double total = 0.0, damping = 0.0;
    int touching = 0;
    for (std::size_t e = 0; e < near_wall_[w].size(); ++e) {
      if (!wall_touch_[w][e]) continue;
      total += wall_f_[w][e];
      ++touching;
      // The dashpot of the step's wall force (advance_impl), for the servo's gain (StressServo).
      const std::int32_t a = near_wall_[w][e];
      if (beta > 0.0 && p_.inv_mass[a] > 0.0) damping += wall_dashpot(beta, k_wall_, p_.inv_mass[a]);
    }
    walls_.force[w] = total;
    walls_.contacts[w] = touching;
    walls_.damping[w] = damping;
  }
}

// The discs' arrays as the contact code reads them.
struct DiscView {
  const double *x, *y, *vx, *vy, *w, *r;
};

// The force of one contact on j (i gets the opposite), with its normal and shear parts.
struct PairForce {
  double fx = 0.0, fy = 0.0, fn = 0.0, fs = 0.0;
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
    // law does not look at the opening, so its open contacts cost no square root.
    const double u_n = Law::kBase ? 0.0 : rs - std::sqrt(d2);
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
  const cl::ContactForces f = law.update(s, cl::ContactKinematics{target - s.u_n, vt * dt});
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
  out.fx = fn * nx + f.f_s * ny;
  out.fy = fn * ny - f.f_s * nx;
  return true;
}

// Contacts per chunk of the base law's two-pass walk (advance_impl): their forces stay in L1.
constexpr std::int32_t kChunkContacts = 128;
// Discs walked and integrated at a time, just after they are prepared, so that a block's arrays
// (about 500 bytes a disc) are still in cache for the walk and the integration. Measured on the
// tiled LAMMPS problem (dem_bench --mode sizes): at 504,000 discs 4,096 gave 2.85-3.08e7
// particle-steps/s against 2.18-2.50e7 in three sweeps; a range of 5,040 discs cut into blocks
// ran about 3 % slower than in one (the arrays are in cache anyway), so a range of up to two
// blocks is one block (not with a lane ring, which holds one block and its reach: advance_impl).
constexpr std::int32_t kFusedDiscs = 4096;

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

// The law's constants the SIMD kernel needs, as the law rounds them.
struct KernelLaw {
  double k_c, k_t, k_s, mu, inv_k_s, R_tb, R_cb, peak_floor;
};

// Software prefetch ahead of the streams of a bed too large for the cache. The hardware prefetcher
// stops at each 4 KiB page, so every page of each of the about twenty arrays a step streams began
// with a miss to memory (the samples' stalls sat on the first loads of the pairs' states and
// dashpot coefficients). On a bed that fits in the cache prefetching is only more instructions
// (about 2 % slower at 5,040 discs), so it is for large beds alone.
//
// The address of base[index], which may lie past the array's end (a prefetch does not fault):
// computed as an integer, not by pointer arithmetic beyond the array.
template <class T>
inline const void* address_of(const T* base, std::ptrdiff_t index) {
  return reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(base) +
                                       static_cast<std::uintptr_t>(index) * sizeof(T));
}
template <class T>
inline void prefetch(const T* base, std::ptrdiff_t index) {
  __builtin_prefetch(address_of(base, index), 0, 3);
}
template <class T>
inline void prefetch_write(const T* base, std::ptrdiff_t index) {
  __builtin_prefetch(address_of(base, index), 1, 3);
}

// The first pass of a chunk four contacts at a time in AVX2 lanes, for k0 <= k < k0 + 4·quads:
// contacts without bond as Law::update_without_bond, intact bonds whose update stays on the
// elastic branches (no tensile break, no crushing, |F_s| at most the envelope's lower bound, so
// no power law) as Law::update. A bond that may break is left untouched for the full law: its
// index goes to `full`, and the count is returned. Each lane does the scalar code's operations
// in its order (IEEE add, multiply, divide and square root round alike in a lane and in a scalar
// register, and the build contracts nothing into FMAs), so a contact gets the same bits on
// either path, on any machine; the law stays the definition (tests compare the two paths).
template <bool kDamped, bool kPrefetch>
__attribute__((target("avx2"))) std::int32_t contact_quads_avx2(
    const KernelLaw& p, const double* m, std::int32_t lane_mask, const std::int32_t* ci,
    const std::int32_t* cj, const double* damping, const double* gap0, cl::BondState* state, double* cfn,
    double* cfs, std::int32_t k0, std::int32_t quads, double dt, double* out_fx, double* out_fy,
    double* out_fs, std::int32_t* full) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d k_c = _mm256_set1_pd(p.k_c), k_t = _mm256_set1_pd(p.k_t), k_s = _mm256_set1_pd(p.k_s);
  const __m256d mu = _mm256_set1_pd(p.mu), inv_ks = _mm256_set1_pd(p.inv_k_s);
  const __m256d minus_r_tb = _mm256_set1_pd(-p.R_tb), r_cb = _mm256_set1_pd(p.R_cb);
  const __m256d peak_floor = _mm256_set1_pd(p.peak_floor);
  const __m256d step = _mm256_set1_pd(dt), one = _mm256_set1_pd(1.0);
  std::int32_t full_count = 0;
  for (std::int32_t q = 0; q < quads; ++q) {
    const std::int32_t k = k0 + 4 * q;
    if constexpr (kPrefetch) {
      constexpr std::int32_t kAhead = 96;  // pairs
      prefetch(state, k + kAhead);
      prefetch(state, k + kAhead + 2);
      if constexpr (kDamped) prefetch(damping, k + kAhead);
      prefetch(ci, k + kAhead);
      prefetch(cj, k + kAhead);
      prefetch_write(cfn, k + kAhead);
      prefetch_write(cfs, k + kAhead);
    }
    const Avx2Columns di = avx2_columns(m, ci[k] & lane_mask, ci[k + 1] & lane_mask, ci[k + 2] & lane_mask,
                                        ci[k + 3] & lane_mask);
    const Avx2Columns dj = avx2_columns(m, cj[k] & lane_mask, cj[k + 1] & lane_mask, cj[k + 2] & lane_mask,
                                        cj[k + 3] & lane_mask);
    const __m256d dx = _mm256_sub_pd(dj.x, di.x);
    const __m256d dy = _mm256_sub_pd(dj.y, di.y);
    const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d ri = di.r, rj = dj.r;
    const __m256d rs = _mm256_add_pd(ri, rj);
    const __m256d open = _mm256_cmp_pd(d2, _mm256_mul_pd(rs, rs), _CMP_GE_OQ);
    cl::BondState* s = state + k;
    const __m256d intact = _mm256_castsi256_pd(_mm256_cmpeq_epi64(
        _mm256_set_epi64x(static_cast<long long>(s[3].status), static_cast<long long>(s[2].status),
                          static_cast<long long>(s[1].status), static_cast<long long>(s[0].status)),
        _mm256_set1_epi64x(static_cast<long long>(cl::BondStatus::intact))));
    const __m256d dist = _mm256_sqrt_pd(d2);
    const __m256d inv_d = _mm256_div_pd(one, dist);
    const __m256d nx = _mm256_mul_pd(dx, inv_d), ny = _mm256_mul_pd(dy, inv_d);
    const __m256d overlap = _mm256_sub_pd(rs, dist);
    const __m256d dvx = _mm256_sub_pd(dj.vx, di.vx);
    const __m256d dvy = _mm256_sub_pd(dj.vy, di.vy);
    const __m256d spin = _mm256_add_pd(_mm256_mul_pd(di.w, ri), _mm256_mul_pd(dj.w, rj));
    const __m256d vt = _mm256_sub_pd(
        _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(dvx, sign), ny), _mm256_mul_pd(dvy, nx)), spin);
    const __m256d du_s = _mm256_mul_pd(vt, step);
    const __m256d u_n0 = _mm256_set_pd(s[3].u_n, s[2].u_n, s[1].u_n, s[0].u_n);
    const __m256d u_s0 = _mm256_set_pd(s[3].u_s, s[2].u_s, s[1].u_s, s[0].u_s);
    const __m256d u_trial = _mm256_add_pd(u_s0, du_s);
    const __m256d f_trial = _mm256_mul_pd(k_s, u_trial);
    const __m256d magnitude = _mm256_andnot_pd(sign, f_trial);

    // Without bond: Law::update_without_bond.
    const __m256d u_n = _mm256_add_pd(u_n0, _mm256_sub_pd(overlap, u_n0));
    const __m256d f_n = _mm256_and_pd(_mm256_cmp_pd(u_n, zero, _CMP_GT_OQ), _mm256_mul_pd(k_c, u_n));
    __m256d limit = _mm256_and_pd(_mm256_cmp_pd(f_n, zero, _CMP_GT_OQ), _mm256_mul_pd(mu, f_n));
    limit = _mm256_blendv_pd(limit, zero, _mm256_cmp_pd(limit, zero, _CMP_LT_OQ));  // std::max(limit, 0)
    const __m256d slides = _mm256_cmp_pd(magnitude, limit, _CMP_GT_OQ);
    const __m256d capped = _mm256_or_pd(_mm256_andnot_pd(sign, limit), _mm256_and_pd(sign, f_trial));
    const __m256d f_s_law = _mm256_blendv_pd(f_trial, capped, slides);
    const __m256d u_s = _mm256_blendv_pd(u_trial, _mm256_mul_pd(f_s_law, inv_ks), slides);
    __m256d fn = _mm256_andnot_pd(open, f_n);
    __m256d f_s = _mm256_andnot_pd(open, f_s_law);
    __m256d new_u_n = _mm256_andnot_pd(open, u_n);
    __m256d new_u_s = _mm256_andnot_pd(open, u_s);

    __m256d dashpot = zero;
    if constexpr (kDamped) {
      const __m256d approach =
          _mm256_xor_pd(_mm256_add_pd(_mm256_mul_pd(dvx, nx), _mm256_mul_pd(dvy, ny)), sign);
      dashpot = _mm256_mul_pd(_mm256_loadu_pd(damping + k), approach);
      const __m256d pressed = _mm256_andnot_pd(open, _mm256_cmp_pd(overlap, zero, _CMP_GT_OQ));
      fn = _mm256_blendv_pd(fn, _mm256_add_pd(fn, dashpot), pressed);
    }
    // Intact bonds on their elastic branches: Law::update's intact path up to the strength checks
    // (skipped where the quad has none, as in unbonded samples: a branch the processor predicts).
    if (_mm256_movemask_pd(intact) != 0) {
      const __m256d u_n_b =
          _mm256_add_pd(u_n0, _mm256_sub_pd(_mm256_sub_pd(overlap, _mm256_loadu_pd(gap0 + k)), u_n0));
      const __m256d f_n_b = _mm256_blendv_pd(_mm256_mul_pd(k_t, u_n_b), _mm256_mul_pd(k_c, u_n_b),
                                             _mm256_cmp_pd(u_n_b, zero, _CMP_GE_OQ));
      const __m256d friction =
          _mm256_and_pd(_mm256_cmp_pd(f_n_b, zero, _CMP_GT_OQ), _mm256_mul_pd(mu, f_n_b));
      const __m256d floor = _mm256_and_pd(_mm256_cmp_pd(f_n_b, minus_r_tb, _CMP_GT_OQ), peak_floor);
      const __m256d lower = _mm256_blendv_pd(floor, friction, _mm256_cmp_pd(floor, friction, _CMP_LT_OQ));
      const __m256d may_fail = _mm256_or_pd(
          _mm256_or_pd(_mm256_cmp_pd(f_n_b, minus_r_tb, _CMP_LT_OQ), _mm256_cmp_pd(f_n_b, r_cb, _CMP_GT_OQ)),
          _mm256_cmp_pd(magnitude, lower, _CMP_GT_OQ));
      const __m256d needs_law = _mm256_and_pd(intact, may_fail);
      // An intact bond's dashpot acts across a gap too.
      const __m256d fn_b = kDamped ? _mm256_add_pd(f_n_b, dashpot) : f_n_b;
      fn = _mm256_blendv_pd(fn, fn_b, intact);
      f_s = _mm256_blendv_pd(f_s, f_trial, intact);
      new_u_n = _mm256_blendv_pd(_mm256_blendv_pd(new_u_n, u_n_b, intact), u_n0, needs_law);
      new_u_s = _mm256_blendv_pd(_mm256_blendv_pd(new_u_s, u_trial, intact), u_s0, needs_law);
      const int law_lanes = _mm256_movemask_pd(needs_law);
      for (int l = 0; law_lanes != 0 && l < 4; ++l) {
        if ((law_lanes >> l) & 1) full[full_count++] = k + l;
      }
    }
    alignas(32) double un_lanes[4], us_lanes[4];
    _mm256_store_pd(un_lanes, new_u_n);
    _mm256_store_pd(us_lanes, new_u_s);
    for (int l = 0; l < 4; ++l) {
      s[l].u_n = un_lanes[l];
      s[l].u_s = us_lanes[l];
    }
    const std::int32_t o = k - k0;
    _mm256_storeu_pd(cfn + k, fn);
    _mm256_storeu_pd(cfs + k, f_s);
    _mm256_storeu_pd(out_fx + o, _mm256_add_pd(_mm256_mul_pd(fn, nx), _mm256_mul_pd(f_s, ny)));
    _mm256_storeu_pd(out_fy + o, _mm256_sub_pd(_mm256_mul_pd(fn, ny), _mm256_mul_pd(f_s, nx)));
    _mm256_storeu_pd(out_fs + o, f_s);
  }
  return full_count;
}

// What the two-pass walk reads and writes (advance_impl's arrays).
struct TwoPassWalk {
  const double* lanes;     // the range's lanes: disc a's at slot a & lane_mask
  std::int32_t lane_mask;  // all ones (lanes by disc) or the ring's size − 1
  const std::int32_t *ci, *cj, *i_begin;
  const double* damping;
  double* gap0;  // reset where a bond breaks
  cl::BondState* state;
  double *cfn, *cfs, *fx, *fy, *tq;
  double dt;
  bool prefetch;  // a bed too large for the cache
};

// The base law's walk over discs [from, to) that have no cross contact, with AVX2: per chunk of
// discs, the contacts' forces four at a time (contact_quads_avx2; the full law for bonds that may
// break and for the chunk's last contacts), then their sums in the one-pass walk's order, so the
// result is the one-pass walk's bit for bit. The one-pass walk branches on whether each contact
// touches, which the processor mispredicts for about every third contact of a frictional packing.
// Returns the first disc not done (a disc with more contacts than a chunk, left to the caller's
// walk).
// Out of line, so that it changes nothing in how the compiler lays out the one-pass walk.
template <bool kDamped, class Law>
[[gnu::noinline]] std::int32_t two_pass_walk(const Law& law_in, const KernelLaw& kernel_law,
                                             const DiscView& view_in, const TwoPassWalk& w, std::int32_t from,
                                             std::int32_t to, BondBreaks& breaks) {
  // Local copies, which no store through a double* can change, so they stay in registers.
  const Law law = law_in;
  const DiscView view = view_in;
  const double dt = w.dt;
  BondBreaks tally{};
  const std::int32_t *ci = w.ci, *cj = w.cj, *ib = w.i_begin;
  const double* damping = w.damping;
  double* gap0 = w.gap0;
  cl::BondState* state = w.state;
  double *cfn = w.cfn, *cfs = w.cfs, *fx = w.fx, *fy = w.fy, *tq = w.tq;
  double chunk_fx[kChunkContacts], chunk_fy[kChunkContacts], chunk_fs[kChunkContacts];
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
        w.prefetch ? contact_quads_avx2<kDamped, true>(kernel_law, w.lanes, w.lane_mask, ci, cj, damping,
                                                       gap0, state, cfn, cfs, k0, quads, dt, chunk_fx,
                                                       chunk_fy, chunk_fs, chunk_full)
                   : contact_quads_avx2<kDamped, false>(kernel_law, w.lanes, w.lane_mask, ci, cj, damping,
                                                        gap0, state, cfn, cfs, k0, quads, dt, chunk_fx,
                                                        chunk_fy, chunk_fs, chunk_full);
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
      cfn[k] = f.fn;
      cfs[k] = f.fs;
    }
    for (; i < next; ++i) {
      double sx = fx[i], sy = fy[i], st = tq[i];
      for (std::int32_t k = ib[i]; k < ib[i + 1]; ++k) {
        const std::int32_t j = cj[k];
        const double f_x = chunk_fx[k - k0], f_y = chunk_fy[k - k0], f_s = chunk_fs[k - k0];
        sx -= f_x;
        sy -= f_y;
        st += f_s;
        fx[j] += f_x;
        fy[j] += f_y;
        tq[j] += f_s;
      }
      fx[i] = sx;
      fy[i] = sy;
      tq[i] = st;
    }
  }
  breaks.broken_tension += tally.broken_tension;
  breaks.broken_shear += tally.broken_shear;
  breaks.crushed += tally.crushed;
  return i;
}
#endif

// What the integration of a range reads and writes (advance_impl's arrays and constants).
struct DiscIntegration {
  double *x, *y, *vx, *vy, *th, *w, *fy;
  const double *fx, *tq, *r, *im, *ii, *x_ref, *y_ref;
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
template <bool kLocalDamping, bool kGravity>
[[gnu::always_inline, BONDLAB_DEM_INTEGRATION_MATH]] inline double integrate_body(const DiscIntegration& d,
                                                                                  std::int32_t begin,
                                                                                  std::int32_t end) {
  double *x = d.x, *y = d.y, *vx = d.vx, *vy = d.vy, *th = d.th, *w = d.w, *fy = d.fy;
  const double *fx = d.fx, *tq = d.tq, *r = d.r, *im = d.im, *ii = d.ii, *xr = d.x_ref, *yr = d.y_ref;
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
template <bool kLocalDamping, bool kGravity>
[[gnu::noinline, BONDLAB_DEM_INTEGRATION_MATH]] double integrate(const DiscIntegration& d, std::int32_t begin,
                                                                 std::int32_t end) {
  return integrate_body<kLocalDamping, kGravity>(d, begin, end);
}
#ifdef BONDLAB_DEM_AVX2
template <bool kLocalDamping, bool kGravity>
[[gnu::noinline, BONDLAB_DEM_INTEGRATION_MATH]] __attribute__((target("avx2"))) double integrate_avx2(
    const DiscIntegration& d, std::int32_t begin, std::int32_t end) {
  return integrate_body<kLocalDamping, kGravity>(d, begin, end);
}
#endif

void Engine::partition(int ranges) {
  const auto n = static_cast<std::int32_t>(p_.size());
  const std::int32_t* ib = i_begin_.data();
  // Split the work by the ranges' shares; the work before disc a grows with a, so each split is a
  // binary search. The shares start equal and follow the measured speed of each thread.
  const auto cost = [&](std::int32_t a) { return work_before(ib, a); };
  // One range needs no shares: the team's are kept for when the tuner returns to it.
  if (ranges > 1 && range_share_.size() != static_cast<std::size_t>(ranges)) {
    range_share_.assign(static_cast<std::size_t>(ranges), 1.0 / ranges);
    range_clock_.assign(static_cast<std::size_t>(ranges), RangeClock{});
    balance_steps_ = 0;
  }
  range_begin_.assign(static_cast<std::size_t>(ranges) + 1, n);
  range_begin_[0] = 0;
  double share_before = 0.0;
  for (int t = 1; t < ranges; ++t) {
    share_before += range_share_[t - 1];
    const double target = cost(n) * share_before;
    std::int32_t lo = range_begin_[t - 1], hi = n;
    while (lo < hi) {
      const std::int32_t mid = lo + (hi - lo) / 2;
      if (cost(mid) < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    range_begin_[t] = lo;
  }
  cross_.clear();
  cross_begin_.assign(static_cast<std::size_t>(ranges) + 1, 0);
  for (int t = 0; t < ranges; ++t) {
    cross_begin_[t] = static_cast<std::int32_t>(cross_.size());
    const std::int32_t end = range_begin_[t + 1];
    for (std::int32_t k = ib[range_begin_[t]]; k < ib[end]; ++k) {
      if (cj_[k] >= end) cross_.push_back(k);
    }
  }
  const auto crossing = static_cast<std::int32_t>(cross_.size());
  cross_begin_[ranges] = crossing;
  cross_by_j_.resize(static_cast<std::size_t>(crossing));
  for (std::int32_t q = 0; q < crossing; ++q) cross_by_j_[q] = q;
  std::stable_sort(cross_by_j_.begin(), cross_by_j_.end(),
                   [&](std::int32_t a, std::int32_t b) { return cj_[cross_[a]] < cj_[cross_[b]]; });
  cross_in_begin_.assign(static_cast<std::size_t>(ranges) + 1, crossing);
  for (int t = 0; t < ranges; ++t) {
    const auto first = std::partition_point(cross_by_j_.begin(), cross_by_j_.end(),
                                            [&](std::int32_t q) { return cj_[cross_[q]] < range_begin_[t]; });
    cross_in_begin_[t] = static_cast<std::int32_t>(first - cross_by_j_.begin());
  }
  // Each range computes the wall forces of its own discs (the lists are in ascending disc order).
  for (int w = 0; w < 4; ++w) {
    const auto& list = near_wall_[w];
    near_wall_begin_[w].resize(static_cast<std::size_t>(ranges) + 1);
    for (int t = 0; t <= ranges; ++t) {
      near_wall_begin_[w][t] = static_cast<std::int32_t>(
          std::lower_bound(list.begin(), list.end(), range_begin_[t]) - list.begin());
    }
    wall_f_[w].assign(list.size(), 0.0);
    wall_touch_[w].assign(list.size(), 0);
  }
  cross_owner_.resize(static_cast<std::size_t>(crossing));
  for (std::int32_t q = 0; q < crossing; ++q) {
    cross_owner_[q] =
        static_cast<std::int32_t>(std::upper_bound(range_begin_.begin(), range_begin_.end(), cj_[cross_[q]]) -
                                  range_begin_.begin() - 1);
  }
  range_tally_.assign(static_cast<std::size_t>(ranges), RangeTally{});
  if (cross_ready_.size() != static_cast<std::size_t>(ranges))
    cross_ready_.assign(static_cast<std::size_t>(ranges), ReadyFlag{});
  cross_fn_.assign(static_cast<std::size_t>(crossing), 0.0);
  cross_gap0_.assign(static_cast<std::size_t>(crossing), 0.0);
  cross_fx_.assign(static_cast<std::size_t>(crossing), 0.0);
  cross_fy_.assign(static_cast<std::size_t>(crossing), 0.0);
  cross_fs_.assign(static_cast<std::size_t>(crossing), 0.0);
  cross_active_.assign(static_cast<std::size_t>(crossing), 0);
  partitioned_for_ = ranges;
}

void Engine::rebalance() {
  // Each range's speed (its work fraction per second) over the last kBalanceSteps; the new shares
  // are proportional to it, half-way from the applied ones so that timing noise does not make them
  // swing. Threads on equal cores keep equal shares; a core slowed by other load gets less work.
  // The fractions are those of the splits in use (not the targets they were cut from), so shares
  // below the repartition threshold do not drift. The partition changes no result, only the time.
  const auto ranges = range_share_.size();
  const std::int32_t* ib = i_begin_.data();
  const auto cost = [&](std::int32_t a) { return work_before(ib, a); };
  const double whole = cost(static_cast<std::int32_t>(p_.size()));
  std::vector<double> applied(ranges), speed(ranges);
  double total = 0.0;
  bool timed = whole > 0.0;
  for (std::size_t t = 0; t < ranges && timed; ++t) {
    applied[t] = (cost(range_begin_[t + 1]) - cost(range_begin_[t])) / whole;
    timed = range_clock_[t].seconds > 0.0;
    if (timed) speed[t] = applied[t] / range_clock_[t].seconds;
    total += speed[t];
  }
  balance_steps_ = 0;
  for (auto& clock : range_clock_) clock.seconds = 0.0;
  if (!timed || !(total > 0.0)) return;  // no timing (e.g. the serial fallback ran): keep the shares
  double change = 0.0;
  std::vector<double> proposed(ranges);
  for (std::size_t t = 0; t < ranges; ++t) {
    proposed[t] = 0.5 * applied[t] + 0.5 * speed[t] / total;
    change = std::max(change, std::fabs(proposed[t] - applied[t]));
  }
  if (change > 0.005) {  // new splits at the next step
    range_share_ = proposed;
    partitioned_for_ = 0;
  }
}

template <class Law, bool kDamped, bool kLocalDamping, bool kGravity>
void Engine::advance_impl(const Law& law_in, History<typename Law::State>& h) {
  using State = typename Law::State;
  // A local copy of the base law: the update inlines against registers. The extended law (a list
  // of effects behind virtual calls) is used where it is, to copy no vector per step.
  using LawHeld = std::conditional_t<Law::kBase, const Law, const Law&>;
  LawHeld law = law_in;
  const std::int64_t m = static_cast<std::int64_t>(ci_.size());
  // thread_cap_: the team OpenMP actually gave at the last step, if smaller than asked for
  // (OMP_DYNAMIC, thread limits, nesting); reset at each list build to try the full count again.
  const int offered = m >= kParallelMinimum ? std::max(1, omp_get_max_threads()) : 1;
  int ranges = s_.adapt_threads ? tuner_.team_for_step(offered) : offered;
  if (thread_cap_ > 0) ranges = std::min(ranges, thread_cap_);
  // The step's time, for the tuner: from the partition (a change of team repartitions) to the
  // end of the pass, without the list build (whose cost does not depend on the team chosen now).
  const double step_started = now_seconds();
  // A step that repartitions (a new team, or the first after a list build) also pays, once, the
  // partition and the wake-up of threads that slept while one thread ran: not what a step on that
  // team costs. Timed, it made a probe on a light step (a loose bed in preparation) find the team
  // "clearly slower" after four steps, and the preparation ran on one thread throughout.
  const bool repartitioned = ranges != partitioned_for_;
  if (repartitioned) partition(ranges);
  const double dt = dt_;
  const bool has_avx2 = simd_contacts_active();  // the integration's AVX2 code, and the walk's:
  // the two-pass walk while intact bonds are at most simd_max_intact_share of the list's pairs.
  const bool use_avx2 = has_avx2 && static_cast<double>(intact_in_list_) <=
                                        s_.simd_max_intact_share * static_cast<double>(ci_.size());
  // The lanes a range's walk reads are those of its discs from the block being walked up to the
  // block's largest j: at most a block plus the list's largest j − i. On a bed larger than that
  // window each range keeps its lanes in a ring of that many slots (a power of two; disc a in slot
  // a & (slots − 1)), which stays in cache: lanes for every disc, written and read back once a
  // step, were 128 bytes of memory traffic per disc on a bed too large for the cache.
  const std::int32_t n = static_cast<std::int32_t>(p_.size());
  const auto ring_slots =
      static_cast<std::int32_t>(std::bit_ceil(static_cast<std::uint32_t>(kFusedDiscs + lane_span_ + 1)));
  const std::int32_t ring = ring_slots < n ? ring_slots : 0;  // 0: lanes by disc
  const bool large_bed = ring > 0;  // the step streams the arrays from memory: prefetch
  const std::size_t lane_slots = ring > 0 ? static_cast<std::size_t>(ring) * static_cast<std::size_t>(ranges)
                                          : static_cast<std::size_t>(n);
  if (Law::kBase && use_avx2 && lanes_.size() != lane_slots) lanes_.resize(lane_slots);
  DiscLanes* const lanes = Law::kBase && use_avx2 ? lanes_.data() : nullptr;
  const std::int32_t lane_mask = ring > 0 ? ring - 1 : -1;
  const auto range_lanes = [&](int t) {
    return lanes != nullptr && ring > 0 ? lanes + static_cast<std::ptrdiff_t>(t) * ring : lanes;
  };
#ifdef BONDLAB_DEM_AVX2
  KernelLaw kernel_law{};
  if constexpr (Law::kBase) {
    const auto& lp = law.parameters();
    kernel_law = {lp.k_c,
                  lp.k_t,
                  lp.k_s,
                  lp.mu,
                  law.inverse_shear_stiffness(),
                  lp.R_tb,
                  lp.R_cb,
                  law.peak_strength_floor()};
  }
#endif
  const double alpha = s_.local_damping;
  const double g = s_.gravity_y;
  const std::int32_t* ci = ci_.data();
  const std::int32_t* cj = cj_.data();
  const std::int32_t* ib = i_begin_.data();
  double* x = p_.x.data();
  double* y = p_.y.data();
  double* vx = p_.vx.data();
  double* vy = p_.vy.data();
  double* th = p_.theta.data();
  double* w = p_.omega.data();
  const double* r = p_.r.data();
  const double* im = p_.inv_mass.data();
  const double* ii = p_.inv_inertia.data();
  const DiscView discs{x, y, vx, vy, w, r};
  const double* xr = x_ref_.data();
  const double* yr = y_ref_.data();
  const bool walls_active = walls_.active;
  const double k_wall = k_wall_;
  const double beta = s_.contact_damping;
  const double* damping = damping_.data();
  State* state = h.state.data();
  double* gap0 = gap0_.data();
  double* cfs = cfs_.data();
  double* cfn = cfn_.data();
  double* fx = fx_.data();
  double* fy = fy_.data();
  double* tq = tq_.data();
  const std::int32_t* range_begin = range_begin_.data();
  const std::int32_t* cross = cross_.data();
  const std::int32_t* cross_begin = cross_begin_.data();
  const std::int32_t* cross_by_j = cross_by_j_.data();
  const std::int32_t* cross_in_begin = cross_in_begin_.data();
  double* cross_fx = cross_fx_.data();
  double* cross_fy = cross_fy_.data();
  double* cross_fs = cross_fs_.data();
  double* cross_fn = cross_fn_.data();
  double* cross_gap0 = cross_gap0_.data();
  if (h.cross_state.size() != cross_fn_.size()) h.cross_state.resize(cross_fn_.size());
  State* cross_state = h.cross_state.data();
  unsigned char* cross_active = cross_active_.data();
  const std::int32_t* cross_owner = cross_owner_.data();
  RangeClock* range_clock = range_clock_.data();
  RangeTally* tally = range_tally_.data();
  ReadyFlag* cross_ready = cross_ready_.data();
  const std::int64_t token = ++pass_;

  // Range t's discs [tally[t].prepared, to) made ready for the walk: forces zeroed, lanes
  // refreshed, wall forces added. Called ahead of the walk in blocks (a disc's sums start from its
  // wall forces, before any contact adds to them), so that what the walk and then the integration
  // read of a block is still in cache: on a large bed three separate sweeps over the arrays each
  // streamed them from memory. Every disc gets the same sums in the same order as with one sweep.
  const auto prepare = [&](int t, std::int32_t to) {
    RangeTally& c = tally[t];
    const std::int32_t from = c.prepared;
    if (to <= from) return;
    // The walk's SIMD kernel reads only the range's own discs (its contacts with other ranges'
    // discs are cross contacts), so each range refreshes its own lanes. Local copies of the
    // pointers, which the compiler keeps in registers.
    const DiscView v = discs;
    double *const zero_x = fx, *const zero_y = fy, *const zero_t = tq;
    DiscLanes* const own = range_lanes(t);
    const std::int32_t mask = lane_mask;
    const bool ahead = large_bed;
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
      if (own != nullptr) own[a & mask] = {v.x[a], v.y[a], v.vx[a], v.vy[a], v.w[a], v.r[a], 0.0, 0.0};
    }
    // Frictionless linear springs (and dashpots with contact damping).
    for (int wl = 0; walls_active && wl < 4; ++wl) {
      const bool vertical = wl <= kRight;  // left/right walls push along x
      const double out = outward(wl);
      const double plane = walls_.pos[wl], plane_velocity = walls_.vel[wl];
      const std::int32_t* list = near_wall_[wl].data();
      double* wall_f = wall_f_[wl].data();
      unsigned char* wall_touch = wall_touch_[wl].data();
      const std::int32_t last = near_wall_begin_[wl][t + 1];
      std::int32_t e = c.wall_next[wl];
      for (; e < last && list[e] < to; ++e) {
        const std::int32_t a = list[e];
        // Penetration of the disc beyond the wall plane.
        const double pen = out * ((vertical ? x[a] : y[a]) - plane) + r[a];
        wall_touch[e] = pen > 0.0;
        if (pen <= 0.0) continue;
        double f = k_wall * pen;
        if (beta > 0.0 && im[a] > 0.0) {
          const double approach = out * ((vertical ? vx[a] : vy[a]) - plane_velocity);
          f += wall_dashpot(beta, k_wall, im[a]) * approach;
        }
        (vertical ? fx[a] : fy[a]) -= out * f;
        wall_f[e] = f;
      }
      c.wall_next[wl] = e;
    }
    c.prepared = to;
  };

  // Range t's head: the cross contacts whose j it owns (after those discs are prepared), added to
  // j at once and stored for the range that owns i; then it tells that range they are ready.
  const auto head = [&](int t) {
    RangeTally& c = tally[t];
    c.prepared = range_begin[t];
    for (int wl = 0; wl < 4; ++wl) c.wall_next[wl] = near_wall_begin_[wl][t];
    const std::int32_t cross_first = cross_in_begin[t], cross_last = cross_in_begin[t + 1];
    if (cross_last > cross_first) prepare(t, cj[cross[cross_by_j[cross_last - 1]]] + 1);
    // By j, then in list order: the order of the one-range walk. The contact's new state and
    // forces go to the cross arrays; i's range copies them into the list when it adds the force.
    // (The list's entries of a cross contact share cache lines with entries i's range writes
    // during its walk: writing them here made the two cores fight over those lines.)
    for (std::int32_t e = cross_first; e < cross_last; ++e) {
      const std::int32_t q = cross_by_j[e];
      const std::int32_t k = cross[q];
      State pair_state = state[k];
      double pair_gap0 = gap0[k];
      PairForce f;
      const bool touching = contact_force<kDamped>(law, discs, ci[k], cj[k], kDamped ? damping[k] : 0.0,
                                                   pair_state, pair_gap0, dt, f, c.breaks);
      cross_active[q] = touching;
      cross_fx[q] = f.fx;
      cross_fy[q] = f.fy;
      cross_fs[q] = f.fs;
      cross_fn[q] = f.fn;
      cross_state[q] = pair_state;
      cross_gap0[q] = pair_gap0;
      if (!touching) continue;
      const std::int32_t j = cj[k];
      fx[j] += f.fx;
      fy[j] += f.fy;
      tq[j] += f.fs;
    }
    std::atomic_ref<std::int64_t>(cross_ready[t].pass).store(token, std::memory_order_release);
  };

  // Range t's walk: disc by disc, its contacts' forces, then its integration.
  // The contact loop over discs [from, to) of a range ending at `end`. kCross: the discs may have
  // cross contacts. Only the last discs of a range have any (the numbering is spatial), so the
  // others run the loop without cross-contact code, which the compiler rewards with tighter code.
  const auto contact_loop = [&]<bool kCross>(std::int32_t from, std::int32_t to, std::int32_t end,
                                             std::int32_t& next_cross, RangeTally& c,
                                             const DiscLanes* own_lanes) {
    // Local copies: the compiler then knows that no store in the loop changes them (through a
    // captured reference it must assume any double store might), and keeps them in registers.
    LawHeld local_law = law;
    const DiscView view = discs;
    const double step = dt;
#ifdef BONDLAB_DEM_AVX2
    if constexpr (Law::kBase && !kCross) {
      if (use_avx2) {
        const TwoPassWalk walk_data{reinterpret_cast<const double*>(own_lanes),
                                    lane_mask,
                                    ci,
                                    cj,
                                    ib,
                                    damping,
                                    gap0,
                                    state,
                                    cfn,
                                    cfs,
                                    fx,
                                    fy,
                                    tq,
                                    step,
                                    large_bed};
        from = two_pass_walk<kDamped>(local_law, kernel_law, view, walk_data, from, to, c.breaks);
      }
    }
#endif
    for (std::int32_t i = from; i < to; ++i) {
      // Disc i's contacts as j were all added before (their i is smaller); now its own. They are
      // sorted by j, so its cross contacts (j in a later range) are the last ones.
      double sx = fx[i], sy = fy[i], st = tq[i];
      const std::int32_t first = ib[i], last = ib[i + 1];
      std::int32_t first_cross = last;
      if constexpr (kCross) {
        while (first_cross > first && cj[first_cross - 1] >= end) --first_cross;
      }
      for (std::int32_t k = first; k < first_cross; ++k) {
        const std::int32_t j = cj[k];
        PairForce f;
        if (!contact_force<kDamped>(local_law, view, i, j, kDamped ? damping[k] : 0.0, state[k], gap0[k],
                                    step, f, c.breaks)) {
          if (cfn[k] != 0.0 || cfs[k] != 0.0) cfn[k] = cfs[k] = 0.0;
          continue;
        }
        sx -= f.fx;
        sy -= f.fy;
        st += f.fs;
        fx[j] += f.fx;
        fy[j] += f.fy;
        tq[j] += f.fs;
        cfn[k] = f.fn;
        cfs[k] = f.fs;
      }
      for (std::int32_t k = first_cross; kCross && k < last; ++k) {
        // Computed by the range that owns j, whose head reads disc i, so disc i waits for it
        // (it is long done: discs with cross contacts sit at the end of the range).
        const std::int32_t q = next_cross++;  // this range's cross contacts come in list order
        const std::atomic_ref<std::int64_t> ready(cross_ready[cross_owner[q]].pass);
        for (int spin = 0; ready.load(std::memory_order_acquire) != token;) {
          if (spin < 1000)
            ++spin;
          else
            std::this_thread::yield();  // the owner was descheduled
        }
        if (cross_active[q]) {
          sx -= cross_fx[q];
          sy -= cross_fy[q];
          st += cross_fs[q];
        }
        state[k] = cross_state[q];
        gap0[k] = cross_gap0[q];
        cfn[k] = cross_fn[q];
        cfs[k] = cross_fs[q];
      }
      fx[i] = sx;
      fy[i] = sy;
      tq[i] = st;
    }
  };

  // Range t's walk: its discs' contacts, then their integration. kCross: there are other ranges.
  // The walls' affine velocity field, v_affine = (ax + gx·x, ay + gy·y): local damping acts on the
  // velocity relative to it (Walls::affine_vel; all zero: the absolute velocity).
  double ax = 0.0, gx = 0.0, ay = 0.0, gy = 0.0;
  if (kLocalDamping && walls_active) {
    const auto& wp = walls_.pos;
    const auto& wv = walls_.affine_vel;
    if (wp[kRight] > wp[kLeft]) gx = (wv[kRight] - wv[kLeft]) / (wp[kRight] - wp[kLeft]);
    if (wp[kTop] > wp[kBottom]) gy = (wv[kTop] - wv[kBottom]) / (wp[kTop] - wp[kBottom]);
    ax = wv[kLeft] - gx * wp[kLeft];
    ay = wv[kBottom] - gy * wp[kBottom];
  }
  const auto walk = [&]<bool kCross>(int t) {
    const double step = dt, alpha_local = alpha, gravity = g;
    const double affine_x0 = ax, affine_gx = gx, affine_y0 = ay, affine_gy = gy;
    RangeTally c{};
    const std::int32_t begin = range_begin[t], end = range_begin[t + 1];
    std::int32_t next_cross = cross_begin[t];
    // The first disc with a cross contact: the i of the range's first one (they are in list order).
    const std::int32_t split =
        kCross && cross_begin[t] < cross_begin[t + 1] ? ci[cross[cross_begin[t]]] : end;
    // Each disc is integrated once its contacts are done: no later contact of the step reads it
    // (a contact (i, j) is computed at i < j; a later range's head, which reads this range's
    // discs of cross contacts, was waited for before they were walked).
    const DiscIntegration discs_of_range{
        x,  y,  vx, vy,   th,          w,       fy,        fx,        tq,        r,         im,
        ii, xr, yr, step, alpha_local, gravity, affine_x0, affine_gx, affine_y0, affine_gy, large_bed};
    const auto integrate_block = [&](std::int32_t from, std::int32_t to) {
#ifdef BONDLAB_DEM_AVX2
      const double d2 = has_avx2 ? integrate_avx2<kLocalDamping, kGravity>(discs_of_range, from, to)
                                 : integrate<kLocalDamping, kGravity>(discs_of_range, from, to);
#else
      const double d2 = integrate<kLocalDamping, kGravity>(discs_of_range, from, to);
#endif
      c.max_d2 = std::max(c.max_d2, d2);
    };
    // With a lane ring a block is never more than kFusedDiscs: the ring holds one and the reach.
    const std::int32_t block =
        ring == 0 && split - begin <= 2 * kFusedDiscs ? std::max(split - begin, 1) : kFusedDiscs;
    for (std::int32_t from = begin; from < split;) {
      const std::int32_t to = std::min(split, from + block);
      // The block's contacts add to discs up to their largest j (each disc's last one).
      std::int32_t reach = to;
      for (std::int32_t i = from; i < to; ++i) {
        if (ib[i + 1] > ib[i]) reach = std::max(reach, cj[ib[i + 1] - 1] + 1);
      }
      prepare(t, reach);
      contact_loop.template operator()<false>(from, to, end, next_cross, c, range_lanes(t));
      integrate_block(from, to);
      from = to;
    }
    prepare(t, end);
    if constexpr (kCross) {
      contact_loop.template operator()<true>(split, end, end, next_cross, c, range_lanes(t));
      integrate_block(split, end);
    }
    tally[t].breaks.broken_tension += c.breaks.broken_tension;
    tally[t].breaks.broken_shear += c.breaks.broken_shear;
    tally[t].breaks.crushed += c.breaks.crushed;
    tally[t].max_d2 = std::max(tally[t].max_d2, c.max_d2);
  };

  for (int t = 0; t < ranges; ++t) tally[t] = RangeTally{};
  if (ranges == 1) {
    head(0);
    walk.template operator()<false>(0);
  } else {
    // One range per thread; the only waits are a walk's for the heads it needs, which never
    // wait themselves. A team smaller than asked for (OMP_DYNAMIC, thread limits) runs all
    // heads, then all walks, on one thread: the same sums, in the same order.
    // Each range's time runs from the fork, so that a thread that wakes late gets less work.
    const double forked = now_seconds();
    int team = ranges;
#pragma omp parallel num_threads(ranges)
    {
      const int t = omp_get_thread_num();
      if (t == 0) team = omp_get_num_threads();
      if (omp_get_num_threads() == ranges) {
        head(t);
        walk.template operator()<true>(t);
        range_clock[t].seconds += now_seconds() - forked;
      } else if (t == 0) {
        for (int u = 0; u < ranges; ++u) head(u);
        for (int u = 0; u < ranges; ++u) walk.template operator()<true>(u);
      }
    }
    if (team < ranges) thread_cap_ = team;  // the next step splits for the team it gets
  }
  if (s_.adapt_threads && !repartitioned) tuner_.record(ranges, now_seconds() - step_started);
  step_team_ = ranges;
  std::int64_t bt = 0, bs = 0, cr = 0;
  double max_d2 = 0.0;
  for (int t = 0; t < ranges; ++t) {
    bt += tally[t].breaks.broken_tension;
    bs += tally[t].breaks.broken_shear;
    cr += tally[t].breaks.crushed;
    max_d2 = std::max(max_d2, tally[t].max_d2);
  }
  if (ranges > 1 && ++balance_steps_ >= kBalanceSteps) rebalance();
  broken_tension_ += bt;
  broken_shear_ += bs;
  crushed_ += cr;
  intact_in_list_ -= bt + bs + cr;
  sum_wall_forces();
  double wall_move = 0.0;
  for (int wl = 0; wl < 4; ++wl) {
    walls_.pos[wl] += dt * walls_.vel[wl];
    wall_move = std::max(wall_move, std::fabs(walls_.pos[wl] - wall_ref_[wl]));
  }
  const double half = 0.5 * s_.skin;
  if (max_d2 > half * half || (walls_.active && wall_move > half)) build_list();
}

void Engine::advance() {
  const bool damped = s_.contact_damping > 0.0, local = s_.local_damping > 0.0, gravity = s_.gravity_y != 0.0;
  // One dispatch per step on the law, then one instantiation per combination of settings, so that
  // the walk carries no branch on either.
  with_law([&]<class Law>(const Law& law, History<typename Law::State>& h) {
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
  });
}

void Engine::step() {
  advance();
  time_ += dt_;
  ++steps_;
}

std::int64_t Engine::bond_contacts(double gap_tolerance) {
  return with_law([&](const auto& law, auto& h) {
    std::int64_t formed = 0;
    auto& state = h.state;
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      const std::int32_t i = ci_[k], j = cj_[k];
      const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i];
      const double overlap = p_.r[i] + p_.r[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap < -gap_tolerance) continue;
      // The bond keeps the contact's shear force and its compression; across a gap it starts
      // stress-free (reference gap gap0), so bonding itself applies no force.
      auto bonded = law.bonded_state(std::max(overlap, 0.0));
      if (bonded.status != cl::BondStatus::intact) {
        state[k].status = bonded.status;
        continue;
      }
      bonded.u_s = overlap > 0.0 ? state[k].u_s : 0.0;
      state[k] = bonded;
      gap0_[k] = std::min(overlap, 0.0);
      ++formed;
    }
    formed_ += formed;
    intact_in_list_ = count_intact_bonds();
    return formed;
  });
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
  return with_law([&](const auto&, const auto& h) {
    std::int64_t count = 0;
    const auto& state = h.state;
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      const std::int32_t i = ci_[k], j = cj_[k];
      const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i], rs = p_.r[i] + p_.r[j];
      count += (dx * dx + dy * dy < rs * rs) || state[k].status == cl::BondStatus::intact;
    }
    return count;
  });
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
  c.intact = count_intact_bonds();
  return c;
}

double Engine::elastic_energy() const {
  double e = with_law([&](const auto& law, const auto& h) {
    double sum = 0.0;
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      if (cfn_[k] == 0.0 && cfs_[k] == 0.0) continue;  // open, or at rest
      sum += law.elastic_energy(h.state[k]);
    }
    return sum;
  });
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
  with_law(
      [&](const auto&, const auto& h) { b += bytes(h.state) + bytes(h.cross_state) + bytes(h.new_state); });
  b += bytes(ci_) + bytes(cj_) + bytes(gap0_) + bytes(damping_) + bytes(cfs_) + bytes(cfn_) +
       bytes(i_begin_) + bytes(range_begin_) + bytes(cross_) + bytes(cross_begin_) + bytes(cross_by_j_) +
       bytes(cross_in_begin_) + bytes(cross_fx_) + bytes(cross_fy_) + bytes(cross_fs_) +
       bytes(cross_active_) + bytes(range_share_) + bytes(range_clock_) + bytes(range_tally_) +
       bytes(cross_ready_) + bytes(cross_owner_) + bytes(cross_fn_) + bytes(cross_gap0_) +
       bytes(candidate_count_);
  for (const auto& v : candidates_) b += bytes(v);
  for (const auto& v : near_wall_) b += bytes(v);
  for (int w = 0; w < 4; ++w) b += bytes(near_wall_begin_[w]) + bytes(wall_f_[w]) + bytes(wall_touch_[w]);
  b += bytes(fx_) + bytes(fy_) + bytes(tq_) + bytes(lanes_) + bytes(x_ref_) + bytes(y_ref_);
  b += bytes(cell_start_) + bytes(cell_items_) + bytes(scratch_) + bytes(new_i_) + bytes(new_j_) +
       bytes(new_gap0_);
  return b + sizeof(*this);
}

std::vector<ContactRecord> Engine::contact_records() const {
  std::vector<ContactRecord> out;
  with_law([&](const auto&, const auto& h) {
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      const auto& s = h.state[k];
      const bool history = s.status != cl::BondStatus::unbonded;
      if (!history && cfn_[k] == 0.0 && cfs_[k] == 0.0 && s.u_n <= 0.0) continue;
      out.push_back({ci_[k], cj_[k], to_record(s), gap0_[k], cfn_[k], cfs_[k]});
    }
  });
  return out;
}

void Engine::restore(const std::vector<ContactRecord>& records, const BondCounts& counts, double time,
                     std::int64_t steps) {
  ci_.clear();
  cj_.clear();
  gap0_.clear();
  with_law([&](const auto&, auto& h) {
    using State = typename std::decay_t<decltype(h.state)>::value_type;
    h.state.clear();
    for (const auto& c : records) h.state.push_back(from_record<State>(c.state));
  });
  for (const auto& c : records) {
    ci_.push_back(c.i);
    cj_.push_back(c.j);
    gap0_.push_back(c.gap0);
  }
  // Records come in list order and the build merges them as the previous list, so they must be
  // strictly increasing in (i, j). Unbonded records touch, hence lie within the cutoff, and the
  // build finds them again; bond histories are kept whatever the distance.
  const auto n = static_cast<std::int32_t>(p_.size());
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    if (!(0 <= ci_[k] && ci_[k] < cj_[k] && cj_[k] < n)) {
      throw std::invalid_argument("a saved contact does not join two discs i < j of the state");
    }
  }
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
