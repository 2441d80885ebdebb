#pragma once
// What the engine's lattice tests share: a square lattice of nearly touching discs numbered in
// random order, and walls closing on it from every side.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "bondlab/dem/state.hpp"

namespace bondlab::dem::test {

inline constexpr double kLatticeDensity = 2650.0;  // [kg/m³]

// An n_side × n_side lattice of discs of radius about 4 mm at 8 mm spacing (gaps below 0.08 mm, so a
// bond tolerance of 0.1 mm bonds every lattice neighbour), with small random velocities and spins,
// numbered in random order when `shuffle` (contacts then join the ranges of two threads).
inline Particles packed_shuffled(int n_side, std::uint64_t seed, bool shuffle = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles lattice;
  for (int a = 0; a < n_side; ++a) {
    for (int b = 0; b < n_side; ++b) {
      lattice.add(a * 8.0e-3, b * 8.0e-3, 4.0e-3 - 0.02e-3 * (1.0 + u(rng)), kLatticeDensity, 1.0);
      lattice.vx.back() = 0.05 * u(rng);
      lattice.vy.back() = 0.05 * u(rng);
      lattice.omega.back() = 5.0 * u(rng);
    }
  }
  std::vector<std::size_t> order(lattice.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (shuffle) std::shuffle(order.begin(), order.end(), rng);
  Particles shuffled;
  for (const std::size_t a : order) {
    shuffled.add(lattice.x[a], lattice.y[a], lattice.r[a], kLatticeDensity, 1.0);
    shuffled.vx.back() = lattice.vx[a];
    shuffled.vy.back() = lattice.vy[a];
    shuffled.omega.back() = lattice.omega[a];
  }
  return shuffled;
}

// Walls about touching the outer discs of an n_side × n_side packed_shuffled lattice, closing at
// `speed` [m/s] from every side.
inline Walls closing_walls(int n_side, double speed) {
  Walls walls;
  const double edge = (n_side - 1) * 8.0e-3;
  walls.pos = {-4.0e-3, edge + 4.0e-3, -4.0e-3, edge + 4.0e-3};
  walls.vel = {speed, -speed, speed, -speed};
  return walls;
}

}  // namespace bondlab::dem::test
