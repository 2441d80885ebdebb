#include "bondlab/dem/validate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bondlab/common/input_error.hpp"

namespace bondlab::dem {
namespace {

std::string text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The key in the role of the location: errors read "sample.density: ...".
[[noreturn]] void refuse(const std::string& key, double value, const std::string& expected) {
  throw InputError(SourceLocation{key, 0, 0},
                   "value " + text(value) + " is out of range: expected " + expected);
}

void in_range(const char* key, double value, double low, double high, const std::string& unit,
              bool low_inclusive = true, bool high_inclusive = true) {
  const bool above_low = low_inclusive ? value >= low : value > low;
  const bool below_high = high_inclusive ? value <= high : value < high;
  if (std::isfinite(value) && above_low && below_high) return;
  refuse(key, value,
         std::string(low_inclusive ? "[" : "(") + text(low) + ", " + text(high) +
             (high_inclusive ? "]" : ")") + (unit.empty() ? "" : " " + unit));
}

void zero_or_in_range(const char* key, double value, double low, double high, const std::string& unit,
                      const std::string& zero_means) {
  if (value == 0.0) return;
  if (std::isfinite(value) && value >= low && value <= high) return;
  refuse(key, value, "0 (" + zero_means + ") or [" + text(low) + ", " + text(high) + "] " + unit);
}

// See kMaxRelativeOverlap.
void overlap_bounded(const char* key, double stress, const Config& c) {
  in_range(key, stress, 0.0, std::numeric_limits<double>::max(), "Pa", false);
  const double k = std::min(c.k_n, c.wall_k_n > 0.0 ? c.wall_k_n : c.k_n);
  const double relative_overlap = stress * c.thickness / k;
  if (relative_overlap <= kMaxRelativeOverlap) return;
  std::ostringstream message;
  message << "value " << stress
          << " Pa is too large for the contact stiffness: it would press discs into each "
          << "other by about " << relative_overlap
          << " of their diameter (stress x thickness / k_n), above the limit " << kMaxRelativeOverlap
          << "; at most " << kMaxRelativeOverlap * k / c.thickness << " Pa with k_n = " << k << " N/m";
  throw InputError(SourceLocation{key, 0, 0}, message.str());
}

}  // namespace

void validate_stresses(const Config& c) {
  overlap_bounded("preparation.pressure", c.pressure, c);
  overlap_bounded("biaxial.sigma3", c.sigma3, c);
}

void validate_config(const Config& c) {
  in_range("sample.n_discs", c.n_discs, 2, 1e7, "discs");
  in_range("sample.size_classes", c.size_classes, 1, 1000, "");
  in_range("sample.d_min", c.d_min, 1e-6, 1.0, "m");
  in_range("sample.d_max", c.d_max, c.d_min, 1.0, "m (d_min .. 1 m)");
  in_range("sample.d50", c.d50, c.d_min, c.d_max, "m (d_min .. d_max)");
  in_range("sample.C_u", c.C_u, 1.0, 100.0, "");
  in_range("sample.density", c.density, 10.0, 1e5, "kg/m3");
  in_range("sample.width", c.width, 2.0 * c.d_max, 1e3, "m (2 d_max .. 1 km)");
  in_range("sample.thickness", c.thickness, 1e-6, 1e3, "m");
  in_range("sample.void_ratio", c.void_ratio, 0.0, 10.0, "", false);
  in_range("preparation.layers", c.layers, 1, c.n_discs, "(1 .. sample.n_discs)");
  in_range("preparation.under_compaction", c.under_compaction, 0.0, 1.0, "", true, false);
  in_range("preparation.compaction_rate", c.compaction_rate, 0.0, 1e3, "1/s", false);
  in_range("preparation.bond_gap_tolerance", c.bond_gap_tolerance, 0.0, 1.0, "(fraction of d_min)");
  if (c.friction >= 0.0 || !std::isfinite(c.friction)) {
    in_range("preparation.friction", c.friction, 0.0, 10.0, "(negative: contact.mu)");
  }
  in_range("preparation.void_ratio_tolerance", c.void_ratio_tolerance, 0.0, 1.0, "");
  in_range("preparation.fixed_rotation", c.fixed_rotation, 0, 2,
           "(0: discs rotate, 1: held during the 1D compression, 2: also during the under-compaction)");
  in_range("contact.k_n", c.k_n, 1e-3, 1e13, "N/m");
  in_range("contact.k_s", c.k_s, 1e-3, 1e13, "N/m");
  in_range("contact.mu", c.mu, 0.0, 10.0, "");
  zero_or_in_range("contact.wall_k_n", c.wall_k_n, 1e-3, 1e13, "N/m", "contact.k_n");
  zero_or_in_range("dem.time_step", c.time_step, 1e-12, 1.0, "s", "time_step_safety x critical");
  in_range("dem.time_step_safety", c.time_step_safety, 0.0, 1.0, "", false);
  in_range("dem.skin", c.skin, 0.0, 5.0 * c.d_max, "m (up to 5 d_max)", false);
  in_range("dem.local_damping", c.local_damping, 0.0, 1.0, "", true, false);
  in_range("dem.contact_damping", c.contact_damping, 0.0, 1.0, "(ratio of critical damping)", true, false);
  in_range("dem.damp_fluctuation", c.damp_fluctuation, 0, 1, "(0 or 1)");
  in_range("dem.threads", c.threads, 0, 4096, "(0: OpenMP default)");
  in_range("equilibrium.unbalanced_force_ratio", c.unbalanced_force_ratio, 0.0, 1.0, "", false);
  in_range("equilibrium.stress_tolerance", c.stress_tolerance, 0.0, 1.0, "", false);
  in_range("equilibrium.max_steps", static_cast<double>(c.max_steps), 1, 1e12, "steps");
  in_range("biaxial.max_axial_strain", c.max_axial_strain, 0.0, 0.9, "", false, false);
  in_range("biaxial.inertial_number", c.inertial_number, 0.0, 1.0, "", false);
  in_range("biaxial.max_inertial_number", c.max_inertial_number, 0.0, 1.0, "", false);
  in_range("biaxial.max_unbalanced_force_ratio", c.max_unbalanced_force_ratio, 0.0, 10.0, "", false);
  in_range("biaxial.strain_rate", c.strain_rate, 0.0, 1e3, "1/s (0: from the inertial number)");
  in_range("biaxial.servo_alpha", c.servo_alpha, 0.0, 1.0, "", false);
  in_range("biaxial.servo_integral", c.servo_integral, 0.0, 1.0, "", true, false);
  in_range("biaxial.servo_max_speed", c.servo_max_speed, 0.0, 10.0, "m/s", false);
  in_range("biaxial.record_every", c.record_every, 0.0, 0.9, "(axial strain)", false);
  in_range("biaxial.snapshot_every", c.snapshot_every, 0.0, 0.9, "(axial strain)", false);
  in_range("biaxial.checkpoint_every", static_cast<double>(c.checkpoint_every), 0, 1e12, "steps");
  validate_stresses(c);
}

std::optional<std::size_t> first_non_finite(const Particles& p) {
  const std::size_t n = p.size();
  for (std::size_t a = 0; a < n; ++a) {
    // One test per disc: the sum is finite only when every term is.
    const double sum = p.x[a] + p.y[a] + p.vx[a] + p.vy[a] + p.theta[a] + p.omega[a];
    if (!std::isfinite(sum)) return a;
  }
  return std::nullopt;
}

void validate_loaded_state(const EngineState& s, const Config& c, const std::string& file) {
  const auto& p = s.particles;
  const auto fail = [&](const std::string& dataset, std::size_t index, const std::string& what) {
    throw InputError(SourceLocation{file, 0, 0},
                     "/state/" + dataset + "[" + std::to_string(index) + "]: " + what);
  };
  if (p.size() < 2) fail("x", p.size(), "a sample needs at least 2 discs, found " + std::to_string(p.size()));
  for (int w = 0; w < 4; ++w) {
    if (!std::isfinite(s.walls.pos[w])) fail("wall_position", w, "not a finite number");
    if (!std::isfinite(s.walls.vel[w])) fail("wall_velocity", w, "not a finite number");
  }
  if (!(s.walls.pos[kLeft] < s.walls.pos[kRight]) || !(s.walls.pos[kBottom] < s.walls.pos[kTop])) {
    fail("wall_position", 0, "the walls do not enclose an area (left < right and bottom < top expected)");
  }
  const double r_low = 0.5 * c.d_min / kRadiusTolerance, r_high = 0.5 * c.d_max * kRadiusTolerance;
  const double slack = 0.5 * c.d_max;  // discs may overlap a wall by part of a radius, not lie beyond it
  for (std::size_t a = 0; a < p.size(); ++a) {
    const auto check_finite = [&](const char* name, double value) {
      if (!std::isfinite(value)) fail(name, a, "not a finite number (" + text(value) + ")");
    };
    check_finite("x", p.x[a]);
    check_finite("y", p.y[a]);
    check_finite("vx", p.vx[a]);
    check_finite("vy", p.vy[a]);
    check_finite("theta", p.theta[a]);
    check_finite("omega", p.omega[a]);
    check_finite("r", p.r[a]);
    check_finite("inv_mass", p.inv_mass[a]);
    check_finite("inv_inertia", p.inv_inertia[a]);
    if (!(p.r[a] > 0.0)) fail("r", a, "radius " + text(p.r[a]) + " m is not positive");
    if (p.r[a] < r_low || p.r[a] > r_high) {
      fail("r", a,
           "radius " + text(p.r[a]) + " m lies outside the sample's grading (" + text(r_low) + " .. " +
               text(r_high) + " m from sample.d_min and sample.d_max)");
    }
    if (p.inv_mass[a] < 0.0 || p.inv_inertia[a] < 0.0) fail("inv_mass", a, "negative inverse mass");
    if (p.x[a] < s.walls.pos[kLeft] - slack || p.x[a] > s.walls.pos[kRight] + slack) {
      fail("x", a,
           "disc at x = " + text(p.x[a]) + " m lies outside the walls (" + text(s.walls.pos[kLeft]) + " .. " +
               text(s.walls.pos[kRight]) + " m)");
    }
    if (p.y[a] < s.walls.pos[kBottom] - slack || p.y[a] > s.walls.pos[kTop] + slack) {
      fail("y", a,
           "disc at y = " + text(p.y[a]) + " m lies outside the walls (" + text(s.walls.pos[kBottom]) +
               " .. " + text(s.walls.pos[kTop]) + " m)");
    }
  }
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    const auto& contact = s.contacts[k];
    const auto& h = contact.state;
    if (!std::isfinite(h.u_n) || !std::isfinite(h.u_s) || !std::isfinite(h.slip) ||
        !std::isfinite(h.u_n_at_event) || !std::isfinite(h.peak_at_break) || !std::isfinite(contact.gap0) ||
        !std::isfinite(contact.f_n) || !std::isfinite(contact.f_s) || !std::isfinite(h.u_r) ||
        !std::isfinite(contact.moment) ||
        !std::all_of(h.history.begin(), h.history.end(), [](double v) { return std::isfinite(v); })) {
      fail("contact_u_n", k, "contact state is not finite");
    }
  }
}

void check_physical_state(const Particles& p, const Walls& w, std::int64_t step, double time) {
  std::ostringstream where;
  where << " at step " << step << " (t = " << time << " s)";
  if (const auto a = first_non_finite(p)) {
    std::ostringstream message;
    message << "numerical blow-up" << where.str() << ": disc " << *a << " has x = " << p.x[*a]
            << ", y = " << p.y[*a] << ", v = (" << p.vx[*a] << ", " << p.vy[*a]
            << ") (time step too large, damping or servo settings out of range?)";
    throw std::runtime_error(message.str());
  }
  for (int k = 0; k < 4; ++k) {
    if (!std::isfinite(w.pos[k]) || !std::isfinite(w.vel[k])) {
      throw std::runtime_error("numerical blow-up" + where.str() + ": wall " + std::to_string(k) +
                               " position or velocity is not finite");
    }
  }
  if (!(w.width() > 0.0) || !(w.height() > 0.0)) {
    throw std::runtime_error("impossible state" + where.str() + ": the walls crossed (width " +
                             text(w.width()) + " m, height " + text(w.height()) + " m)");
  }
  const double solid = p.solid_area();
  const double void_ratio = (w.width() * w.height() - solid) / solid;
  if (!(void_ratio > 0.0)) {
    throw std::runtime_error("impossible state" + where.str() + ": void ratio " + text(void_ratio) +
                             " (the walls squeezed the discs into each other)");
  }
}

void check_series_is_physical(const std::vector<SeriesRow>& series) {
  if (series.empty()) throw std::runtime_error("the biaxial test recorded no state");
  for (const auto& row : series) {
    const double values[] = {row.time, row.axial_strain, row.volumetric_strain, row.sigma1, row.sigma3, row.p,
                             row.q,    row.void_ratio};
    bool finite = true;
    for (const double v : values) finite = finite && std::isfinite(v);
    if (!finite || !(row.void_ratio > 0.0)) {
      std::ostringstream message;
      message << "impossible state at step " << row.step << " (t = " << row.time << " s, axial strain "
              << row.axial_strain << "): void ratio " << row.void_ratio << ", q " << row.q << " Pa, sigma3 "
              << row.sigma3 << " Pa; no result written";
      throw std::runtime_error(message.str());
    }
  }
}

}  // namespace bondlab::dem
