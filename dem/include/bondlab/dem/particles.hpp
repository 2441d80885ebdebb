#pragma once
// Discs in structure-of-arrays form: the contact and integration loops stream through one array
// per quantity, which keeps them vectorisable and cache-friendly. All SI.

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace bondlab::dem {

struct Particles {
  std::vector<double> x, y;         // centre [m]
  std::vector<double> vx, vy;       // velocity [m/s] (leapfrog: at the half step)
  std::vector<double> theta;        // rotation [rad], counter-clockwise positive
  std::vector<double> omega;        // angular velocity [rad/s]
  std::vector<double> r;            // radius [m]
  std::vector<double> inv_mass;     // 1/m [1/kg]; 0 holds the disc's velocity fixed (tests, drivers)
  std::vector<double> inv_inertia;  // 1/I, I = m r²/2 for a disc [1/(kg m²)]

  [[nodiscard]] std::size_t size() const noexcept { return x.size(); }

  // The mass of a disc of radius r, density rho and thickness t, and its inverse moment of inertia.
  [[nodiscard]] static double disc_mass(double radius, double rho, double thickness) {
    return rho * std::numbers::pi * radius * radius * thickness;
  }
  [[nodiscard]] static double disc_inverse_inertia(double radius, double rho, double thickness) {
    return 2.0 / (disc_mass(radius, rho, thickness) * radius * radius);
  }

  // Appends a disc of radius r, density rho and thickness t at rest.
  void add(double px, double py, double radius, double rho, double thickness) {
    const double mass = disc_mass(radius, rho, thickness);
    x.push_back(px);
    y.push_back(py);
    vx.push_back(0.0);
    vy.push_back(0.0);
    theta.push_back(0.0);
    omega.push_back(0.0);
    r.push_back(radius);
    inv_mass.push_back(1.0 / mass);
    inv_inertia.push_back(disc_inverse_inertia(radius, rho, thickness));
  }
  [[nodiscard]] double mass(std::size_t i) const { return inv_mass[i] > 0.0 ? 1.0 / inv_mass[i] : 0.0; }
  [[nodiscard]] double inertia(std::size_t i) const {
    return inv_inertia[i] > 0.0 ? 1.0 / inv_inertia[i] : 0.0;
  }
  // Holds disc i at its current velocity: forces no longer change it.
  void fix(std::size_t i) {
    inv_mass[i] = 0.0;
    inv_inertia[i] = 0.0;
  }
  [[nodiscard]] double solid_area() const {
    double a = 0.0;
    for (const double radius : r) a += std::numbers::pi * radius * radius;
    return a;
  }
};

}  // namespace bondlab::dem
