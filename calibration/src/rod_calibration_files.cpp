// The files of `bondlab calibrate DATA --out DIR` (rod_calibration.hpp).
#include <fmt/ostream.h>

#include <algorithm>

#include "bondlab/calibration/bootstrap.hpp"
#include "bondlab/calibration/rod_calibration.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/distributions.hpp"
#include "bondlab/common/gnuplot.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {

// `curves`: the fit whose model curves are written (the law with effects when it was fitted).
void write_curves_csv(const std::filesystem::path& file, const Dataset& data, const JointFitResult& curves) {
  write_file_atomically(file, [&](std::ostream& out) {
    // A moment view (rotation tests) holds rotation [rad] and moment [N*m] in these columns.
    out << "test_id,displacement_m,measured_N,model_N\n";
    for (std::size_t t = 0; t < data.tests.size(); ++t) {
      const auto& c = data.tests[t].curve;
      for (std::size_t i = 0; i < c.force.size(); ++i) {
        fmt::print(out, "{},{:.10g},{:.10g},{:.10g}\n", c.test_id, c.displacement[i], c.force[i],
                   curves.tests[t].model[i]);
      }
    }
  });
}

// The envelope from just above -R_tb to beyond the largest shear normal force, with its 95 % band,
// and the measured peaks.
void write_envelope_csv(const std::filesystem::path& dir, const CalibrationResult& r) {
  double f_max = 0.0;
  for (const auto& p : r.staged.shear_peaks) f_max = std::max(f_max, p.normal_force);
  const double f_min = -0.99 * r.parameters.R_tb;
  f_max = std::max(1.25 * f_max, 1.0);
  const double z95 = distributions::normal_quantile(0.975);
  write_file_atomically(dir / "envelope_fit.csv", [&](std::ostream& out) {
    out << "normal_force_N,peak_N,ci95_low_N,ci95_high_N\n";
    for (int i = 0; i <= 200; ++i) {
      const double f_n = f_min + (f_max - f_min) * i / 200.0;
      const auto e = fitted_envelope(r.joint, f_n);
      out << f_n << "," << e.peak << "," << e.peak - z95 * e.standard_error << ","
          << e.peak + z95 * e.standard_error << "\n";
    }
  });
  write_file_atomically(dir / "shear_peaks.csv", [&](std::ostream& out) {
    out << "normal_force_N,peak_N\n";
    for (const auto& p : r.staged.shear_peaks) out << p.normal_force << "," << p.peak << "\n";
  });
}

void plot_curves(const std::filesystem::path& dir, const Dataset& data) {
  const std::size_t n = data.tests.size();
  const std::size_t columns = std::min<std::size_t>(4, n);
  const std::size_t rows = (n + columns - 1) / columns;
  const std::string curves = gnuplot_quote(dir / "fitted_curves.csv");
  std::string script = "set multiplot layout " + std::to_string(rows) + "," + std::to_string(columns) + "\n";
  script +=
      "set xlabel 'displacement [mm]'\nset ylabel 'force [kN]'\nset key top right font ',8'\nset format x "
      "'%.2g'\nset xtics rotate by -30\n";
  for (const auto& test : data.tests) {
    const std::string id = test.id();
    script += "set title '" + id + " (" + std::string(cl::to_string(test.type())) +
              (test.type() == cl::TestType::shear
                   ? ", F_n = " + std::to_string(test.normal_force() / 1e3).substr(0, 5) + " kN"
                   : "") +
              ")' noenhanced\n";
    const std::string select = "(strcol(1) eq '" + id + "' ? ";
    script += "plot " + curves + " skip 1 using " + select + "$2*1e3 : 1/0):" + select +
              "$3/1e3 : 1/0) with points pt 7 ps 0.3 lc rgb '#808080' title 'measured', " + curves +
              " skip 1 using " + select + "$2*1e3 : 1/0):" + select +
              "$4/1e3 : 1/0) with lines lw 2 lc rgb '#c00000' title 'fitted'\n";
  }
  script += "unset multiplot\n";
  render_png(dir / "fitted_curves.png", script, 360 * static_cast<int>(columns) + 80,
             300 * static_cast<int>(rows) + 40);
}

void plot_envelope(const std::filesystem::path& dir) {
  const std::string envelope = gnuplot_quote(dir / "envelope_fit.csv");
  const std::string peaks = gnuplot_quote(dir / "shear_peaks.csv");
  render_png(
      dir / "envelope.png",
      "set title 'peak shear strength: Eq. 1 fitted, 95 % band'\nset xlabel 'normal force F_n [kN]'\n"
      "set ylabel 'peak shear force [kN]'\nset key top left\nplot " +
          envelope +
          " skip 1 using ($1/1e3):($3/1e3):($4/1e3) with filledcurves lc rgb '#f0c0c0' title '95 % band', " +
          envelope +
          " skip 1 using ($1/1e3):($2/1e3) with lines lw 2 lc rgb '#c00000' title 'fitted R_{sb}', " + peaks +
          " skip 1 using ($1/1e3):($2/1e3) with points pt 7 ps 1.2 lc rgb 'black' title 'measured peaks'\n",
      900, 600);
}

}  // namespace

std::vector<std::string> write_rod_calibration(const std::filesystem::path& dir, const Dataset& dataset,
                                               const RodCalibration& calibration, bool plots) {
  std::filesystem::create_directories(dir);
  cl::write_law_file(dir / "law.toml", calibration.law);
  write_file_atomically(dir / "report.json",
                        [&](std::ostream& out) { out << calibration.report.dump(2) << "\n"; });
  write_curves_csv(dir / "fitted_curves.csv", dataset, calibration.curves_fit());
  write_envelope_csv(dir, calibration.result);
  std::vector<std::string> written{"law.toml", "report.json", "fitted_curves.csv", "envelope_fit.csv",
                                   "shear_peaks.csv"};
  if (calibration.result.bootstrap) {
    write_bootstrap_laws_csv(dir / "bootstrap_laws.csv", *calibration.result.bootstrap);
    written.emplace_back("bootstrap_laws.csv");
  }
  if (plots) {
    plot_curves(dir, dataset);
    plot_envelope(dir);
    written.insert(written.end(), {"fitted_curves.png", "envelope.png"});
  }
  return written;
}

}  // namespace bondlab::calibration
