#include "bondlab/dem/grading.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

namespace bondlab::dem {
namespace {

// Diameter where the piecewise-linear curve (d_c, P_c) reaches `fraction`.
double passing_diameter(const std::vector<double>& d, const std::vector<double>& P, double fraction) {
  if (fraction <= P.front()) return d.front();
  for (std::size_t c = 1; c < d.size(); ++c) {
    if (P[c] >= fraction) return d[c - 1] + (d[c] - d[c - 1]) * (fraction - P[c - 1]) / (P[c] - P[c - 1]);
  }
  return d.back();
}

// Class mass fractions from a target curve that is piecewise linear through (d_min, P0),
// (d10, 0.1), (d50, 0.5), (d60, 0.6), (d_max, 1): the class cumulatives are the curve at the class
// diameters. d10 is then tuned (bisection) until the discrete curve's C_u equals the target.
std::vector<double> class_cumulative(const std::vector<double>& dc, const GradingTarget& t, double d10) {
  const double d60 = t.C_u * d10;
  const double P0 = 0.5 * 0.1 * (dc[1] - dc[0]) / std::max(d10 - dc[0], 1e-12);  // smallest class
  const std::vector<double> xs{t.d_min, d10, t.d50, d60, t.d_max};
  const std::vector<double> ys{std::min(P0, 0.09), 0.1, 0.5, 0.6, 1.0};
  std::vector<double> P(dc.size());
  for (std::size_t c = 0; c < dc.size(); ++c) {
    const double d = dc[c];
    std::size_t s = 1;
    while (s + 1 < xs.size() && d > xs[s]) ++s;
    P[c] = ys[s - 1] + (ys[s] - ys[s - 1]) * (d - xs[s - 1]) / (xs[s] - xs[s - 1]);
  }
  P.back() = 1.0;
  return P;
}

}  // namespace

GradingStats grading_stats(const std::vector<double>& diameters) {
  GradingStats s;
  if (diameters.empty()) return s;
  std::map<double, double> mass;  // diameter -> area (mass per unit thickness and density)
  double total = 0.0;
  for (const double d : diameters) {
    mass[d] += d * d;
    total += d * d;
  }
  std::vector<double> d, P;
  double cumulative = 0.0;
  for (const auto& [diameter, m] : mass) {
    cumulative += m;
    d.push_back(diameter);
    P.push_back(cumulative / total);
  }
  s.classes = static_cast<int>(d.size());
  s.d_min = d.front();
  s.d_max = d.back();
  s.d10 = passing_diameter(d, P, 0.1);
  s.d50 = passing_diameter(d, P, 0.5);
  s.d60 = passing_diameter(d, P, 0.6);
  s.C_u = s.d60 / s.d10;
  return s;
}

std::vector<double> generate_diameters(const GradingTarget& t, int count, std::uint64_t seed) {
  if (t.classes < 2 || !(t.d_min > 0.0) || !(t.d_max > t.d_min) || !(t.d50 > t.d_min && t.d50 < t.d_max) ||
      !(t.C_u >= 1.0) || count < 1) {
    throw std::invalid_argument("grading: need classes >= 2, 0 < d_min < d50 < d_max, C_u >= 1, count >= 1");
  }
  std::vector<double> dc(t.classes);
  for (int c = 0; c < t.classes; ++c) dc[c] = t.d_min + (t.d_max - t.d_min) * c / (t.classes - 1);

  // d60 = C_u·d10 must lie between d50 and d_max, d10 between d_min and d50.
  double lo = std::max(t.d_min, t.d50 / t.C_u) + 1e-9, hi = std::min(t.d50, t.d_max / t.C_u) - 1e-9;
  if (!(lo < hi)) throw std::invalid_argument("grading: C_u is incompatible with d_min, d50 and d_max");
  const auto discrete_cu = [&](double d10) {
    const auto P = class_cumulative(dc, t, d10);
    return passing_diameter(dc, P, 0.6) / passing_diameter(dc, P, 0.1);
  };
  // The discrete C_u grows with the target d10's spread; bisect on d10 (monotone in practice).
  const bool increasing = discrete_cu(hi) > discrete_cu(lo);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if ((discrete_cu(mid) < t.C_u) == increasing)
      lo = mid;
    else
      hi = mid;
  }
  const auto P = class_cumulative(dc, t, 0.5 * (lo + hi));

  // Mass fraction per class -> number of discs (mass ∝ d²), largest remainder rounding.
  std::vector<double> share(t.classes);
  double norm = 0.0;
  for (int c = 0; c < t.classes; ++c) {
    share[c] = (P[c] - (c > 0 ? P[c - 1] : 0.0)) / (dc[c] * dc[c]);
    norm += share[c];
  }
  std::vector<int> n(t.classes);
  std::vector<std::pair<double, int>> remainder;
  int assigned = 0;
  for (int c = 0; c < t.classes; ++c) {
    const double exact = count * share[c] / norm;
    n[c] = static_cast<int>(std::floor(exact));
    assigned += n[c];
    remainder.emplace_back(exact - n[c], c);
  }
  std::sort(remainder.begin(), remainder.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  for (int q = 0; assigned < count; ++q, ++assigned) ++n[remainder[q % t.classes].second];

  std::vector<double> out;
  out.reserve(count);
  for (int c = 0; c < t.classes; ++c) out.insert(out.end(), n[c], dc[c]);
  // Fisher-Yates with our own draw: std::shuffle's algorithm is not fixed by the standard.
  std::mt19937_64 rng(seed);
  for (std::size_t a = out.size(); a > 1; --a) std::swap(out[a - 1], out[rng() % a]);
  return out;
}

}  // namespace bondlab::dem
