#include "biaxial_report.hpp"

#include <cstdio>
#include <string>

#include "bondlab/dem/convergence_run.hpp"

namespace bondlab::app {
namespace {

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

void print_figures(const dem::BiaxialSummary& f, const dem::BiaxialResult& result) {
  std::printf(
      "peak q = (s1-s3)/2 %.2f kPa at eps_a %.2f%%%s; residual q %.2f kPa; eps_v min %.2f%%, final %.2f%%\n",
      f.peak_q / 1e3, 100.0 * f.axial_strain_at_peak,
      f.peak_is_distinct ? "" : " (no distinct peak: the curve does not soften)", f.residual_q / 1e3,
      100.0 * f.min_volumetric_strain, 100.0 * f.final_volumetric_strain);
  std::printf("bonds formed %lld, broken %lld tension + %lld shear, %lld crushed\n",
              static_cast<long long>(f.bonds_formed), static_cast<long long>(f.bonds_broken_tension),
              static_cast<long long>(f.bonds_broken_shear), static_cast<long long>(f.bonds_crushed));
  std::printf(
      "sigma3 servo error after %.1f%% strain: max %.3f%%, mean %.3f%%; inertial number nominal %.2e, "
      "measured median %.2e (max %.2e); unbalanced-force ratio median %.2e; dt %.3g s; %.1f s wall\n",
      100.0 * dem::kSettleStrain, 100.0 * f.sigma3_error_max, 100.0 * f.sigma3_error_mean,
      result.info.inertial_number, f.inertial_number_median, f.inertial_number_max,
      f.unbalanced_force_ratio_median, result.info.time_step, result.wall_seconds);
  std::printf("contact kernel: %s\n", result.info.contact_kernel.c_str());
  for (const auto& violation : f.quasi_static_violations) {
    std::fprintf(
        stderr,
        "bondlab biaxial: WARNING: the test was not quasi-static: %s; lower biaxial.inertial_number\n",
        violation.c_str());
  }
}

void print_change(const dem::ConvergenceChange& c) {
  const std::string name =
      c.halving == dem::Halving::time_step ? "time step" : std::string(dem::halving_name(c.halving));
  std::printf(
      "half the %s (%s): peak q %.2f kPa (%+.2f %%), residual q %.2f kPa (%+.2f %%), max dilation "
      "%.3f %% (%+.3f %% strain): %s\n",
      name.c_str(), joined(c.settings).c_str(), c.figures.peak_q / 1e3, 100.0 * c.peak_q_change,
      c.figures.residual_q / 1e3, 100.0 * c.residual_q_change, 100.0 * c.figures.max_dilation,
      100.0 * c.max_dilation_change, c.within_tolerance ? "within tolerance" : "NOT within tolerance");
  for (const auto& violation : dem::convergence_violations(c)) {
    std::fprintf(stderr, "bondlab biaxial: WARNING: not converged: %s\n", violation.c_str());
  }
}

}  // namespace

void print_biaxial_report(const dem::BiaxialSummary& figures, const dem::BiaxialResult& result,
                          const std::vector<dem::ConvergenceChange>& changes,
                          const std::vector<dem::Halving>& halvings, const std::filesystem::path& dir,
                          bool plots) {
  print_figures(figures, result);
  for (const auto& c : changes) print_change(c);
  std::string series_files;
  for (const auto h : halvings) series_files += ", " + dem::halved_series_name(h);
  std::printf("wrote %s/{results.h5, results.xdmf, series.csv, summary.json%s%s}\n", dir.string().c_str(),
              series_files.c_str(),
              plots ? ", q_axial_strain.png, volumetric_axial_strain.png, bonds_axial_strain.png" : "");
}

}  // namespace bondlab::app
