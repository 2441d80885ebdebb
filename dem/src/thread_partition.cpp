// How a step's work is shared over threads: the discs split into contiguous ranges by the
// measured speed of each thread, the cross contacts between ranges (computed by the range that
// owns j and handed to i's range), each range's share of the near-wall discs, and the periodic
// update of the shares. The partition changes no result, only the time.
#include <algorithm>
#include <cmath>
#include <vector>

#include "engine_internal.hpp"

namespace bondlab::dem {
namespace {
// The work of discs 0..a−1 in a step: their contacts as i (the law) plus their integration,
// worth about half a contact each. i_begin is the list's start index of each disc's contacts.
inline double work_before(const std::int32_t* i_begin, std::int32_t a) noexcept {
  return static_cast<double>(i_begin[a]) + 0.5 * static_cast<double>(a);
}
}  // namespace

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
  cross_m_.assign(
      std::holds_alternative<contactlaw::ExtendedLaw>(law_) ? static_cast<std::size_t>(crossing) : 0, 0.0);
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
}  // namespace bondlab::dem
