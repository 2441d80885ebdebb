#pragma once
// Four rigid, frictionless walls bounding the sample: left (x = pos[0]), right (x = pos[1]),
// bottom (y = pos[2]) and top (y = pos[3]). Each moves at its own velocity, set by the protocol
// before every step (strain control) or by a StressServo.

#include <algorithm>
#include <array>
#include <cmath>

namespace bondlab::dem {

enum WallId : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };

struct Walls {
  bool active = true;
  std::array<double, 4> pos{0.0, 1.0, 0.0, 1.0};  // [m]
  std::array<double, 4> vel{0.0, 0.0, 0.0, 0.0};  // [m/s]
  // Measured at the last step: normal force the discs exert on each wall (compression positive)
  // and the number of discs touching it.
  std::array<double, 4> force{0.0, 0.0, 0.0, 0.0};
  std::array<int, 4> contacts{0, 0, 0, 0};
  // Summed dashpot coefficient 2β√(k_wall·m) of the discs touching each wall at the last step
  // [N·s/m]; zero without contact damping. The wall force above includes their viscous forces.
  std::array<double, 4> damping{0.0, 0.0, 0.0, 0.0};
  // Integral part of each wall's servo velocity [m/s] (StressServo), part of the saved state.
  std::array<double, 4> servo_integral{0.0, 0.0, 0.0, 0.0};
  // Velocities of the mean deformation the walls impose [m/s]: the engine's local damping acts on
  // each disc's velocity relative to the affine field they define (x-velocity interpolated linearly
  // between the left and right walls, y between bottom and top). Zero: damping of the absolute
  // velocity (PFC). A protocol that deforms the sample sets them (the imposed axial rate, the
  // lateral walls' smoothed servo rate less their common drift, which no reference may follow
  // between frictionless platens: docs/dem.md): damping the absolute velocity of discs carried by
  // an imposed deformation makes a drag against that deformation whatever the sign of their
  // unbalanced force, which adds to the measured strength and grows with the loading rate.
  std::array<double, 4> affine_vel{0.0, 0.0, 0.0, 0.0};

  [[nodiscard]] double width() const noexcept { return pos[kRight] - pos[kLeft]; }
  [[nodiscard]] double height() const noexcept { return pos[kTop] - pos[kBottom]; }
  // Wall stress = force / (wall length · thickness), compression positive.
  [[nodiscard]] double stress(int wall, double thickness) const noexcept {
    const double length = wall <= kRight ? height() : width();
    return force[wall] / (length * thickness);
  }
  // σ_xx and σ_yy as the mean of the two opposite walls.
  [[nodiscard]] double sigma_x(double thickness) const noexcept {
    return 0.5 * (stress(kLeft, thickness) + stress(kRight, thickness));
  }
  [[nodiscard]] double sigma_y(double thickness) const noexcept {
    return 0.5 * (stress(kBottom, thickness) + stress(kTop, thickness));
  }
};

// Outward unit direction of each wall along its axis: moving a wall by +outward·v opens the box.
[[nodiscard]] inline double outward(int wall) noexcept {
  return wall == kLeft || wall == kBottom ? -1.0 : 1.0;
}

// Stress servo as in PFC and YADE: v = G·(σ_measured − σ_target) along the wall's outward normal,
// with G = α·A / (k_wall_sum·Δt) where A is the wall area (length·thickness) and k_wall_sum the
// summed normal stiffness of the disc-wall contacts, so that a wall closes a fraction α of its
// stress error in one step at most; the speed is capped at v_max.
// With contact damping the disc-wall dashpots make the measured force grow with the wall's own
// speed, c_sum·v (c_sum = Walls::damping), a speed the servo set from the previous step's force: a
// feedback of loop gain G·c_sum/A, which exceeds 1 for β above about 0.15 at the default time step,
// and the wall then oscillates at its speed cap and never settles. The gain therefore divides by
// k_wall_sum·Δt + c_sum, the force change per unit of wall velocity over one step, which keeps that
// loop gain below α; without contact damping c_sum = 0 and G is the PFC/YADE gain.
// A purely proportional servo lags behind a wall that must keep moving (the lateral walls while
// the sample dilates): its stress error is v/G. An integral term, adding κ·G·(σ − σ_target) per
// step to a stored velocity (capped at v_max), removes that lag; κ = 0 gives the PFC/YADE servo.
// κ is kept far below 1 so that the integral acts over thousands of steps, much longer than the
// time a stress wave needs to cross the sample.
struct StressServo {
  double alpha = 0.5;     // fraction of the stress error corrected per step [-]
  double v_max = 0.05;    // speed cap [m/s]
  double integral = 0.0;  // κ, integral gain per step [-]

  [[nodiscard]] double velocity(Walls& walls, int wall, double target, double thickness, double k_wall,
                                double dt) const noexcept {
    const double length = wall <= kRight ? walls.height() : walls.width();
    const double area = length * thickness;
    // A wall touching nothing approaches as if one contact carried its load, at capped speed.
    const double k_sum = k_wall * std::max(walls.contacts[wall], 1);
    const double gain = alpha * area / (k_sum * dt + walls.damping[wall]);
    const double error = walls.stress(wall, thickness) - target;
    double& stored = walls.servo_integral[wall];
    stored = std::clamp(stored + integral * gain * error, -v_max, v_max);
    const double v = std::clamp(gain * error + stored, -v_max, v_max);
    return outward(wall) * v;
  }
};

}  // namespace bondlab::dem
