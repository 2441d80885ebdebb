#include "rod_output.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <set>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/rod_csv.hpp"

namespace bondlab::app {
namespace cl = bondlab::contactlaw;

void print_rod_summary_table(std::ostream& out, const cl::LawFile& law,
                             const std::vector<cl::RodTestRun>& runs) {
  out << "law: " << law.name << (law.description.empty() ? "" : " — " + law.description) << "\n";
  fmt::print(out, "{:<8} {:<12} {:>9} {:>13} {:>11} {:>10} {:>12}  {}\n", "test", "type", "F_n[kN]", "k[N/m]",
             "peak[kN]", "at[mm]", "resid[kN]", "failure");
  for (const auto& run : runs) {
    const auto s = cl::summarize(run);
    fmt::print(out, "{:<8} {:<12} {:>9.3f} {:>13.4e} {:>11.4f} {:>10.5f} {:>12.4f}  {}\n", s.test_id,
               cl::to_string(s.type), s.normal_force / 1e3, s.stiffness, s.peak_force / 1e3,
               s.peak_displacement * 1e3, s.residual_force / 1e3,
               s.failure ? cl::to_string(*s.failure) : std::string_view("-"));
  }
}

nlohmann::json summary_json(const std::vector<cl::RodTestRun>& runs) {
  auto list = nlohmann::json::array();
  for (const auto& run : runs) {
    const auto s = cl::summarize(run);
    list.push_back(
        {{"test_id", s.test_id},
         {"test_type", cl::to_string(s.type)},
         {"normal_force_N", s.normal_force},
         {"stiffness_N_per_m", s.stiffness},
         {"peak_force_N", s.peak_force},
         {"peak_displacement_m", s.peak_displacement},
         {"residual_force_N", s.residual_force},
         {"failure", s.failure ? nlohmann::json(cl::to_string(*s.failure)) : nlohmann::json(nullptr)}});
  }
  return list;
}

void write_json_file(const std::filesystem::path& path, const nlohmann::json& json) {
  write_file_atomically(path, [&](std::ostream& out) { out << json.dump(2) << "\n"; });
}

void write_rod_outputs(const std::filesystem::path& directory, const cl::LawFile& law,
                       const std::vector<cl::RodTestRun>& runs, bool plots) {
  std::filesystem::create_directories(directory);
  std::vector<cl::RodCurve> curves;
  curves.reserve(runs.size());
  for (const auto& run : runs) curves.push_back(run.curve);
  cl::write_rod_csv(directory / "rod_tests.csv", curves);
  write_json_file(directory / "summary.json", summary_json(runs));
  write_file_atomically(directory / "envelope.csv", [&](std::ostream& out) {
    out << "normal_force_N,R_sb_N,R_sbr_N\n";
    for (const auto& point : cl::sample_envelope(law.parameters))
      fmt::print(out, "{:.10g},{:.10g},{:.10g}\n", point.f_n, point.peak, point.residual);
  });
  cl::write_law_file(directory / "law.toml", law);
  if (!plots) return;

  // One panel per test type that was run; shear curves labelled by their normal force.
  std::set<cl::TestType> types;
  for (const auto& curve : curves) types.insert(curve.type);
  const std::string data = gnuplot_quote(directory / "rod_tests.csv");
  std::string script = "set multiplot layout 1," + std::to_string(types.size()) +
                       " title 'bondlab rod tests: " + law.name + "'\nset grid\nset key top right\n";
  for (const auto type : types) {
    const std::string name(cl::to_string(type));
    double u_max = 0.0;
    for (const auto& curve : curves) {
      if (curve.type == type && !curve.displacement.empty())
        u_max = std::max(u_max, curve.displacement.back());
    }
    script += "set title '" + name +
              "'\nset xlabel 'displacement [mm]'\nset ylabel 'force [kN]'\nset xrange [0:" +
              std::to_string(u_max * 1e3) + "]\nplot ";
    bool first = true;
    for (const auto& curve : curves) {
      if (curve.type != type) continue;
      const std::string label = type == cl::TestType::shear
                                    ? fmt::format("F_n = {:.3g} kN", curve.normal_force / 1e3)
                                    : curve.test_id;
      script += std::string(first ? "" : ", ") + data + " skip 1 using ($4*1e3):(strcol(1) eq '" +
                curve.test_id + "' ? $5/1e3 : NaN) with lines lw 2 title '" + label + "'";
      first = false;
    }
    script += "\n";
  }
  script += "unset multiplot\n";
  render_png(directory / "rod_tests.png", script, 400 * static_cast<int>(types.size()) + 200, 500);

  const std::string envelope = gnuplot_quote(directory / "envelope.csv");
  render_png(directory / "envelope.png",
             "set title 'shear strength envelope (cf. paper Fig. 11): " + law.name +
                 "'\nset grid\nset xlabel 'normal force F_n [kN] (compression +)'\nset ylabel 'shear "
                 "strength [kN]'\n"
                 "set key top left\nplot " +
                 envelope + " skip 1 using ($1/1e3):($2/1e3) with lines lw 2 title 'peak R_{sb}', " +
                 envelope + " skip 1 using ($1/1e3):($3/1e3) with lines lw 2 dt 2 title 'residual R_{sbr}'\n",
             900, 600);
}

}  // namespace bondlab::app
