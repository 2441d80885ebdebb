// The files of `bondlab diagnose --out DIR`: the curves with both models and the flagged samples,
// the ranking and the before/after table as CSV, and their PNG plots (gnuplot; plots are a
// convenience, a missing gnuplot only warns).
#include <fmt/ostream.h>

#include <algorithm>
#include <set>
#include <string>
#include <utility>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/diagnosis/diagnosis_report.hpp"

namespace bondlab::diagnosis {

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;

namespace {

using FlaggedSamples = std::set<std::pair<std::size_t, std::size_t>>;  // (test, sample)

// The samples of the base law's systematic segments.
FlaggedSamples flagged_samples(const Diagnosis& d, const std::vector<cal::AnalysedTest>& staged) {
  FlaggedSamples flagged;
  for (const auto& s : d.base.segments) {
    if (!s.systematic) continue;
    for (const auto t : s.test_indices) {
      for (const auto& b : staged[t].segments.branches()) {
        if (b.kind != s.branch) continue;
        for (std::size_t i = b.range.begin; i < b.range.end; ++i) flagged.insert({t, i});
      }
    }
  }
  return flagged;
}

void write_curves_csv(const std::filesystem::path& file, const Diagnosis& d,
                      const std::vector<cal::AnalysedTest>& staged, const FlaggedSamples& flagged) {
  write_file_atomically(file, [&](std::ostream& out) {
    out << "test_id,test_type,normal_force_N,displacement_m,measured_N,base_model_N,final_model_N,branch,"
           "flagged\n";
    for (std::size_t t = 0; t < d.data.tests.size(); ++t) {
      const auto& c = d.data.tests[t].curve;
      for (std::size_t i = 0; i < c.force.size(); ++i) {
        const auto branch = staged[t].segments.branch_at(i);
        fmt::print(out, "{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{}\n", c.test_id,
                   cl::to_string(c.type), c.normal_force, c.displacement[i], c.force[i],
                   d.base.fit.tests[t].model[i], d.final_model.fit.tests[t].model[i],
                   branch ? cl::to_string(*branch) : "", flagged.contains({t, i}) ? 1 : 0);
      }
    }
  });
}

void write_ranking_csv(const std::filesystem::path& file, const Diagnosis& d) {
  write_file_atomically(file, [&](std::ostream& out) {
    out << "effect,delta_bic,delta_aic,rmse_N,explained_share,supported\n";
    if (d.steps.empty()) return;
    for (const auto& c : d.steps.front().candidates) {
      out << c.effect->name() << "," << c.delta_bic << "," << c.delta_aic << "," << c.model.rmse << ","
          << c.explained << "," << (c.supported ? 1 : 0) << "\n";
    }
  });
}

void write_before_after_csv(const std::filesystem::path& file, const Diagnosis& d) {
  write_file_atomically(file, [&](std::ostream& out) {
    out << "test_id,base_rmse_in_noise,final_rmse_in_noise\n";
    for (std::size_t t = 0; t < d.data.tests.size(); ++t) {
      const auto& b = d.base.fit.tests[t];
      const auto& f = d.final_model.fit.tests[t];
      out << b.test_id << "," << (b.sigma > 0 ? d.base.test_rmse[t] / b.sigma : 0.0) << ","
          << (f.sigma > 0 ? d.final_model.test_rmse[t] / f.sigma : 0.0) << "\n";
    }
  });
}

// One panel per test, up to four in a row; `body` plots one test, its id written @ID@.
struct TestGrid {
  const cal::Dataset& data;
  std::size_t columns = std::min<std::size_t>(4, data.tests.size());
  std::size_t rows = (data.tests.size() + columns - 1) / columns;

  [[nodiscard]] std::string script(const std::string& title, const std::string& body) const {
    std::string script = "set multiplot layout " + std::to_string(rows) + "," + std::to_string(columns) +
                         " title '" + title +
                         "'\nset key top right font ',7'\nset xlabel 'displacement [mm]' font ',8'\n";
    for (const auto& test : data.tests) {
      std::string b = body;
      for (std::size_t at = b.find("@ID@"); at != std::string::npos; at = b.find("@ID@"))
        b.replace(at, 4, test.id());
      const std::string label = fmt::format("{} ({}, F_n = {:g} kN)", test.id(), cl::to_string(test.type()),
                                            test.normal_force() / 1e3);
      script += "set title '" + label + "' font ',9'\n" + b + "\n";
    }
    return script + "unset multiplot\n";
  }
  void render(const std::filesystem::path& png, const std::string& title, const std::string& body) const {
    render_png(png, script(title, body), 350 * static_cast<int>(columns), 280 * static_cast<int>(rows) + 40);
  }
};

std::string final_label(const Diagnosis& d) {
  return d.missing_effects.empty() ? "" : "base + selected effects";
}

void plot_curves_and_residuals(const std::filesystem::path& dir, const Diagnosis& d) {
  const std::string curves = gnuplot_quote(dir / "diagnosis_curves.csv");
  const std::string sel = "strcol(1) eq '@ID@'";
  const std::string final = final_label(d);
  const TestGrid grid{d.data};
  std::string body =
      "set ylabel 'force [kN]' font ',8'\nplot " + curves + " skip 1 using ($4*1e3):(" + sel +
      " ? $5/1e3 : NaN) with points pt 7 ps 0.2 lc rgb '#999999' title 'measured', " + curves +
      " skip 1 using ($4*1e3):(" + sel +
      " && $9 == 1 ? $5/1e3 : NaN) with points pt 7 ps 0.3 lc rgb '#d62728' title 'flagged', " + curves +
      " skip 1 using ($4*1e3):(" + sel + " ? $6/1e3 : NaN) with lines lw 2 lc rgb '#1f77b4' title 'base law'";
  if (!final.empty()) {
    body += ", " + curves + " skip 1 using ($4*1e3):(" + sel +
            " ? $7/1e3 : NaN) with lines lw 2 dt 2 lc rgb '#2ca02c' title '" + final + "'";
  }
  grid.render(dir / "curves.png", "measured vs model; flagged segments in red", body);
  grid.render(
      dir / "residuals.png", "residual (measured - base law) vs displacement",
      "set ylabel 'residual [N]' font ',8'\nplot " + curves + " skip 1 using ($4*1e3):(" + sel +
          " ? $5-$6 : NaN) with points pt 7 ps 0.2 lc rgb '#1f77b4' title 'base', " + curves +
          " skip 1 using ($4*1e3):(" + sel +
          " && $9 == 1 ? $5-$6 : NaN) with points pt 7 ps 0.3 lc rgb '#d62728' title 'flagged'" +
          (final.empty() ? std::string()
                         : ", " + curves + " skip 1 using ($4*1e3):(" + sel +
                               " ? $5-$7 : NaN) with points pt 7 ps 0.2 lc rgb '#2ca02c' title 'final'"));
}

void plot_ranking(const std::filesystem::path& dir) {
  const std::string ranking = gnuplot_quote(dir / "ranking.csv");
  render_png(
      dir / "ranking.png",
      "set title 'candidate effects on the base law: ΔBIC (negative = supported; clipped at ±1e4)'\n"
      "set style fill solid 0.7\nset boxwidth 0.6\nset xtics rotate by -35 font ',9' noenhanced\nset grid y\n"
      "set ylabel 'ΔBIC'\nplot " +
          ranking +
          " skip 1 using 0:($2 < -1e4 ? -1e4 : ($2 > 1e4 ? 1e4 : $2)):xtic(1) "
          "with boxes lc rgb '#1f77b4' notitle, -10 with lines dt 2 lc rgb '#d62728' title 'ΔBIC = -10'\n",
      1000, 600);
}

void plot_before_after(const std::filesystem::path& dir, const Diagnosis& d) {
  const std::string before_after = gnuplot_quote(dir / "before_after.csv");
  const std::string final = final_label(d);
  render_png(
      dir / "before_after.png",
      "set title 'rmse per test in units of the noise: base law vs " +
          (final.empty() ? std::string("base law (no effect selected)") : final) +
          "'\nset style data histograms\nset style histogram cluster gap 1\nset style fill solid 0.7\n"
          "set xtics rotate by -45 font ',8' noenhanced\nset grid y\nset logscale y\nset ylabel 'rmse / "
          "σ'\nplot " +
          before_after +
          " skip 1 using 2:xtic(1) title 'base', '' skip 1 using 3 title 'final', 1 with lines dt 2 lc rgb "
          "'black' title 'noise'\n",
      1100, 600);
}

}  // namespace

void write_report_files(const std::filesystem::path& dir, const Diagnosis& d, bool plots) {
  std::filesystem::create_directories(dir);
  const auto staged = cal::analyse_dataset(d.data);
  write_curves_csv(dir / "diagnosis_curves.csv", d, staged, flagged_samples(d, staged));
  write_ranking_csv(dir / "ranking.csv", d);
  if (!plots) return;
  plot_curves_and_residuals(dir, d);
  plot_ranking(dir);
  write_before_after_csv(dir / "before_after.csv", d);
  plot_before_after(dir, d);
}

}  // namespace bondlab::diagnosis
