#include "bondlab/contactlaw/path_csv.hpp"

#include <fmt/printf.h>

#include <algorithm>
#include <cmath>

namespace bondlab::contactlaw {
namespace {

std::string number(double v) { return fmt::sprintf("%.17g", v); }

// Displacement and force along the loading direction of a test of this type.
std::pair<double, double> along(TestType type, const PathSample& s) {
  switch (type) {
    case TestType::tension: return {-s.u_n, 0.0 - s.f_n};
    case TestType::compression: return {s.u_n, s.f_n};
    default: return {s.u_s, s.f_s};
  }
}

}  // namespace

void write_path_csv(std::ostream& out, std::span<const PathRun> runs) {
  out << "test_id,test_type,segment,normal_displacement_m,shear_displacement_m,rotation_rad,normal_force_N,"
         "shear_force_N,moment_Nm,status\n";
  for (const auto& run : runs) {
    for (const auto& s : run.samples) {
      out << run.name << "," << to_string(run.type) << "," << s.segment + 1 << "," << number(s.u_n) << ","
          << number(s.u_s) << "," << number(s.theta) << "," << number(s.f_n) << "," << number(s.f_s) << ","
          << number(s.moment) << "," << to_string(s.status) << "\n";
    }
  }
}

void write_rod_csv_with_rotation(std::ostream& out, std::span<const PathRun> runs) {
  out << "test_id,test_type,normal_force_N,displacement_m,force_N,rotation_rad,moment_Nm\n";
  for (const auto& run : runs) {
    const bool held = run.type != TestType::tension && run.type != TestType::compression;
    const double held_force = held && !run.samples.empty() ? run.samples.back().f_n : 0.0;
    for (const auto& s : run.samples) {
      const auto [u, f] = along(run.type, s);
      out << run.name << "," << to_string(run.type) << "," << number(held ? held_force : 0.0) << ","
          << number(std::fabs(u)) << "," << number(f) << "," << number(s.theta) << "," << number(s.moment)
          << "\n";
    }
  }
}

PathAgreement compare_paths(std::span<const PathRun> a, std::span<const PathRun> b) {
  PathAgreement out;
  if (a.size() != b.size()) return {0.0, "different numbers of runs", false};
  for (std::size_t r = 0; r < a.size(); ++r) {
    const auto& x = a[r].samples;
    const auto& y = b[r].samples;
    if (x.size() != y.size() || a[r].changes.size() != b[r].changes.size()) {
      return {out.worst_relative, a[r].name + ": different samples or failures", false};
    }
    double scale[3] = {0.0, 0.0, 0.0};
    for (const auto& s : x) {
      scale[0] = std::max(scale[0], std::fabs(s.f_n));
      scale[1] = std::max(scale[1], std::fabs(s.f_s));
      scale[2] = std::max(scale[2], std::fabs(s.moment));
    }
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double d[3] = {x[k].f_n - y[k].f_n, x[k].f_s - y[k].f_s, x[k].moment - y[k].moment};
      for (int c = 0; c < 3; ++c) {
        if (!(scale[c] > 0.0)) continue;
        const double relative = std::fabs(d[c]) / scale[c];
        if (relative > out.worst_relative) {
          out.worst_relative = relative;
          out.where = a[r].name + " sample " + std::to_string(k);
        }
      }
    }
  }
  return out;
}

}  // namespace bondlab::contactlaw
