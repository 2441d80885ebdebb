// The engine's Verlet list: a cell grid, the candidate pairs within the cutoff (searched on all
// threads, each over a block of discs), merged with the old list so that every pair present in
// both keeps its history, the discs within reach of each wall, and the per-disc index of the list.
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine_internal.hpp"

namespace bondlab::dem {

using engine_detail::kParallelMinimum;
using engine_detail::pair_key;
namespace cl = bondlab::contactlaw;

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

namespace {

// The cell grid of the candidate search over the discs' bounding box.
struct CellGrid {
  double xmin = 0.0, ymin = 0.0, cell = 0.0;
  int nx = 1, ny = 1;

  [[gnu::always_inline]] inline void cell_of(const Particles& p, std::int32_t a, int& cx, int& cy) const {
    cx = std::min(nx - 1, static_cast<int>((p.x[a] - xmin) / cell));
    cy = std::min(ny - 1, static_cast<int>((p.y[a] - ymin) / cell));
  }
};

// A cell is at least one cutoff wide, so every candidate lies in the 3×3 cells around a disc;
// the grid is coarsened for dilute clouds so that it never has many more cells than discs.
[[gnu::always_inline]] inline CellGrid make_cell_grid(const Particles& p, std::int32_t n, double skin) {
  double xmin = p.x[0], xmax = p.x[0], ymin = p.y[0], ymax = p.y[0], rmax = 0.0;
  for (std::int32_t a = 0; a < n; ++a) {
    xmin = std::min(xmin, p.x[a]);
    xmax = std::max(xmax, p.x[a]);
    ymin = std::min(ymin, p.y[a]);
    ymax = std::max(ymax, p.y[a]);
    rmax = std::max(rmax, p.r[a]);
  }
  double cell = 2.0 * rmax + skin;
  const double extent_x = xmax - xmin, extent_y = ymax - ymin;
  while ((extent_x / cell + 1.0) * (extent_y / cell + 1.0) > 4.0 * n + 16.0) cell *= 1.5;
  const int nx = static_cast<int>(extent_x / cell) + 1;
  const int ny = static_cast<int>(extent_y / cell) + 1;
  return {xmin, ymin, cell, nx, ny};
}

// Discs sorted into their cells: cell c holds cell_items[cell_start[c] .. cell_start[c+1]),
// ascending within each cell.
[[gnu::always_inline]] inline void bin_discs(const Particles& p, std::int32_t n, const CellGrid& g,
                                             std::vector<std::int32_t>& cell_start,
                                             std::vector<std::int32_t>& cell_items,
                                             std::vector<std::int32_t>& scratch) {
  cell_start.assign(static_cast<std::size_t>(g.nx) * g.ny + 1, 0);
  cell_items.resize(n);
  for (std::int32_t a = 0; a < n; ++a) {
    int cx, cy;
    g.cell_of(p, a, cx, cy);
    ++cell_start[static_cast<std::size_t>(cy) * g.nx + cx + 1];
  }
  for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
  scratch.assign(cell_start.begin(), cell_start.end() - 1);
  for (std::int32_t a = 0; a < n; ++a) {  // ascending a within each cell
    int cx, cy;
    g.cell_of(p, a, cx, cy);
    cell_items[scratch[static_cast<std::size_t>(cy) * g.nx + cx]++] = a;
  }
}

// The search for candidates runs on all threads, each over a contiguous block of discs i with
// its own list; the merge reads the lists in block order, i.e. in (i, j) order.
void find_candidates(const Particles& p, std::int32_t n, const CellGrid& g, double skin, int blocks,
                     const std::vector<std::int32_t>& cell_start, const std::vector<std::int32_t>& cell_items,
                     std::vector<std::vector<std::int32_t>>& candidates,
                     std::vector<std::int32_t>& candidate_count) {
  candidates.resize(static_cast<std::size_t>(blocks));
  candidate_count.resize(static_cast<std::size_t>(n));
  const int nx = g.nx, ny = g.ny;
#pragma omp parallel for schedule(static, 1) num_threads(blocks) if (blocks > 1)
  for (int b = 0; b < blocks; ++b) {
    auto& found = candidates[b];
    found.clear();
    const auto first = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * b / blocks);
    const auto last = static_cast<std::int32_t>(static_cast<std::int64_t>(n) * (b + 1) / blocks);
    for (std::int32_t i = first; i < last; ++i) {
      int cx, cy;
      g.cell_of(p, i, cx, cy);
      const std::size_t start = found.size();
      const double xi = p.x[i], yi = p.y[i], ri = p.r[i] + skin;
      for (int gy = std::max(0, cy - 1); gy <= std::min(ny - 1, cy + 1); ++gy) {
        for (int gx = std::max(0, cx - 1); gx <= std::min(nx - 1, cx + 1); ++gx) {
          const std::size_t c = static_cast<std::size_t>(gy) * nx + gx;
          for (std::int32_t q = cell_start[c]; q < cell_start[c + 1]; ++q) {
            const std::int32_t j = cell_items[q];
            if (j <= i) continue;
            const double dx = p.x[j] - xi, dy = p.y[j] - yi, cut = ri + p.r[j];
            if (dx * dx + dy * dy < cut * cut) found.push_back(j);
          }
        }
      }
      std::sort(found.begin() + static_cast<std::ptrdiff_t>(start), found.end());
      candidate_count[i] = static_cast<std::int32_t>(found.size() - start);
    }
  }
}

// Disc -> its contacts as i: a range of the sorted list; `lane_span`: the largest j − i.
[[gnu::always_inline]] inline void index_by_i(const std::vector<std::int32_t>& ci,
                                              const std::vector<std::int32_t>& cj, std::int32_t n,
                                              std::vector<std::int32_t>& i_begin, std::int32_t& lane_span) {
  const std::size_t m = ci.size();
  i_begin.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++i_begin[ci[k] + 1];
  for (std::int32_t a = 0; a < n; ++a) i_begin[a + 1] += i_begin[a];
  lane_span = 0;
  for (std::int32_t a = 0; a < n; ++a) {
    if (i_begin[a + 1] > i_begin[a]) lane_span = std::max(lane_span, cj[i_begin[a + 1] - 1] - a);
  }
}

// Discs that may reach a wall before the next build.
[[gnu::always_inline]] inline void find_near_walls(const Particles& p, std::int32_t n, const Walls& walls,
                                                   double skin,
                                                   std::array<std::vector<std::int32_t>, 4>& near_wall) {
  for (int w = 0; w < 4; ++w) near_wall[w].clear();
  if (!walls.active) return;
  for (std::int32_t a = 0; a < n; ++a) {
    const double reach = p.r[a] + skin;
    if (p.x[a] - walls.pos[kLeft] < reach) near_wall[kLeft].push_back(a);
    if (walls.pos[kRight] - p.x[a] < reach) near_wall[kRight].push_back(a);
    if (p.y[a] - walls.pos[kBottom] < reach) near_wall[kBottom].push_back(a);
    if (walls.pos[kTop] - p.y[a] < reach) near_wall[kTop].push_back(a);
  }
}

}  // namespace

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
    const CellGrid grid = make_cell_grid(p_, n, s_.skin);
    bin_discs(p_, n, grid, cell_start_, cell_items_, scratch_);
    // As many threads as the step that called for the build (the tuner's choice), else OpenMP's.
    const int blocks =
        n >= kParallelMinimum ? std::max(1, step_team_ > 0 ? step_team_ : omp_get_max_threads()) : 1;
    find_candidates(p_, n, grid, s_.skin, blocks, cell_start_, cell_items_, candidates_, candidate_count_);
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
  // The moments of laws with effects (the base law has none, and no array for them).
  cfm_.assign(std::holds_alternative<cl::ExtendedLaw>(law_) ? m : 0, 0.0);
  intact_in_list_ = count_intact_bonds();
  index_by_i(ci_, cj_, n, i_begin_, lane_span_);
  partitioned_for_ = 0;  // the ranges' cross contacts are those of the old list
  thread_cap_ = 0;
  find_near_walls(p_, n, walls_, s_.skin, near_wall_);
}

}  // namespace bondlab::dem
