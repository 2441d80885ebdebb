#include "rodtest_path.hpp"

#include <fmt/printf.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/path_csv.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/dem/rod_engine.hpp"
#include "command.hpp"
#include "rod_output.hpp"

namespace bondlab::app {
namespace {

namespace cl = bondlab::contactlaw;

std::vector<cl::PathRun> run_specimens(const cl::RodPath& path, int specimens, const auto& driver) {
  if (specimens == 0) return {cl::run_path(driver, path)};
  std::vector<cl::PathRun> runs;
  for (int k = 1; k <= specimens; ++k) {
    auto p = path;
    p.specimen = static_cast<std::uint64_t>(k);
    p.name = path.name + "-" + std::to_string(k);
    runs.push_back(cl::run_path(driver, p));
  }
  return runs;
}

struct Peaks {
  double f_s = 0.0, moment = 0.0;
};
Peaks peaks_of(const cl::PathRun& run) {
  Peaks p;
  for (const auto& s : run.samples) {
    p.f_s = std::max(p.f_s, std::fabs(s.f_s));
    p.moment = std::max(p.moment, std::fabs(s.moment));
  }
  return p;
}

void print_table(const std::vector<cl::PathRun>& runs) {
  std::cout << fmt::sprintf("%-16s %-14s %8s %12s %12s  %s\n", "test", "type", "samples", "max|F_s|[kN]",
                            "max|M|[N*m]", "failures");
  for (const auto& run : runs) {
    const auto peaks = peaks_of(run);
    std::string failures;
    for (const auto& c : run.changes)
      failures += (failures.empty() ? "" : ", ") + std::string(cl::to_string(c.to)) + " at sample " +
                  std::to_string(c.sample);
    std::cout << fmt::sprintf("%-16s %-14s %8zu %12.4f %12.4f  %s\n", run.name,
                              std::string(cl::to_string(run.type)), run.samples.size(), peaks.f_s / 1e3,
                              peaks.moment, failures.empty() ? "-" : failures);
    if (run.stopped) std::cout << "  stopped: " << *run.stopped << "\n";
  }
}

nlohmann::json summary(const std::vector<cl::PathRun>& runs) {
  auto tests = nlohmann::json::array();
  for (const auto& run : runs) {
    const auto peaks = peaks_of(run);
    auto failures = nlohmann::json::array();
    for (const auto& c : run.changes) {
      const auto& s = run.samples.at(c.sample);
      failures.push_back({{"sample", c.sample},
                          {"from", cl::to_string(c.from)},
                          {"to", cl::to_string(c.to)},
                          {"normal_force_N", s.f_n},
                          {"shear_force_N", s.f_s},
                          {"moment_Nm", s.moment}});
    }
    tests.push_back({{"test_id", run.name},
                     {"test_type", cl::to_string(run.type)},
                     {"samples", run.samples.size()},
                     {"max_abs_shear_force_N", peaks.f_s},
                     {"max_abs_moment_Nm", peaks.moment},
                     {"failures", failures},
                     {"stopped", run.stopped ? nlohmann::json(*run.stopped) : nlohmann::json(nullptr)}});
  }
  return {{"tests", tests}};
}

void plot(const std::filesystem::path& dir, const std::vector<cl::PathRun>& runs) {
  const std::string csv = gnuplot_quote(dir / "path.csv");
  std::string script =
      "set datafile separator ','\nset grid\nset key outside right\nset multiplot layout 2,1\n"
      "set xlabel 'step'\nset ylabel 'force [kN]'\nplot " +
      csv + " every ::1 using 0:($8/1000) with lines title 'F_s', " + csv +
      " every ::1 using 0:($7/1000) with lines title 'F_n'\nset ylabel 'moment [N m]'\nplot " + csv +
      " every ::1 using 0:9 with lines title 'M'\nunset multiplot\n";
  (void)runs;
  render_png(dir / "path.png", script, 1200, 900);
}

}  // namespace

int run_rodtest_path(const RodtestPathOptions& o, const cl::LawFile& law_file, const cl::AnyLaw& law) {
  if (o.specimens < 0) throw InputError("--specimens must be at least 1");
  const auto path = cl::read_path_file(o.path_file);
  const bool rotates = std::any_of(path.segments.begin(), path.segments.end(), [](const auto& s) {
    return s[cl::Dof::rotation].mode != cl::DofControl::Mode::hold;
  });
  const bool law_rotates = std::visit([](const auto& l) { return l.uses_rotation(); }, law);
  if (rotates && !law_rotates) {
    std::cerr << "bondlab rodtest: note: the path rotates the contact but the law has no rolling effect "
                 "(bond_rolling, rolling_friction): its moment stays 0\n";
  }
  const auto runs =
      std::visit([&](const auto& typed) { return run_specimens(path, o.specimens, typed); }, law);
  print_table(runs);
  if (o.dem) {
    const dem::TwoDiscRod rod(law, path.mean_radius);
    const auto in_dem = run_specimens(path, o.specimens, rod);
    const auto agreement = cl::compare_paths(runs, in_dem);
    constexpr double kAgreement = 1e-9;
    std::cout << fmt::sprintf(
        "\nDEM engine (two discs) vs rod driver: largest force or moment difference %.3g of its channel's "
        "scale "
        "(%s; required <= %.0e)\n",
        agreement.worst_relative, agreement.where, kAgreement);
    if (!agreement.consistent || !(agreement.worst_relative <= kAgreement)) {
      std::cerr << "bondlab rodtest: the DEM engine disagrees with the rod driver ("
                << (agreement.consistent ? "forces" : agreement.where) << ")\n";
      return kExitFailure;
    }
  }
  if (!o.out.empty()) {
    OutputSet outputs(o.out);
    const auto dir = outputs.staging();
    write_file_atomically(dir / "path.csv", [&](std::ostream& out) { cl::write_path_csv(out, runs); });
    write_file_atomically(dir / "rod_tests.csv",
                          [&](std::ostream& out) { cl::write_rod_csv_with_rotation(out, runs); });
    write_json_file(dir / "summary.json", summary(runs));
    cl::write_law_file(dir / "law.toml", law_file);
    if (o.plots) plot(dir, runs);
    outputs.commit();
    std::cout << "wrote " << o.out << "/{path.csv, rod_tests.csv, summary.json, law.toml"
              << (o.plots ? ", path.png" : "") << "}\n";
  }
  return kExitOk;
}

}  // namespace bondlab::app
