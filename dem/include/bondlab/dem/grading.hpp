#pragma once
// Grain size distribution of the sample (paper Section 3.2, Fig. 12): a number of discrete size
// classes between d_min and d_max whose mass-passing curve has the given d50 and C_u = d60/d10.

#include <cstdint>
#include <vector>

namespace bondlab::dem {

struct GradingTarget {
  int classes = 10;
  double d_min = 0.0, d_max = 0.0;  // [m]
  double d50 = 0.0;                 // [m]
  double C_u = 1.0;                 // d60 / d10
};

// Mass-passing (area-passing in 2D) statistics of a set of diameters. The curve passes through
// (d_c, fraction of mass in discs with d <= d_c) at each distinct diameter and is interpolated
// linearly between them, as a sieve curve.
struct GradingStats {
  double d_min = 0.0, d_max = 0.0, d10 = 0.0, d50 = 0.0, d60 = 0.0, C_u = 0.0;
  int classes = 0;
};
[[nodiscard]] GradingStats grading_stats(const std::vector<double>& diameters);

// `count` diameters in `classes` equally spaced classes from d_min to d_max, with class masses
// chosen so that the mass-passing curve hits d10, d50 and d60 (see grading.cpp), shuffled with
// `seed`. Deterministic for a given seed.
[[nodiscard]] std::vector<double> generate_diameters(const GradingTarget& target, int count,
                                                     std::uint64_t seed);

}  // namespace bondlab::dem
