// bondlab diagnose — how far and where the base law misses measured rod curves, and which effect
// is missing (docs/effects.md).
#include <fmt/ostream.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/diagnosis/diagnose.hpp"
#include "bondlab/diagnosis/diagnosis_html.hpp"
#include "bondlab/diagnosis/diagnosis_json.hpp"
#include "command.hpp"
#include "rod_output.hpp"

namespace bondlab::app {
namespace {

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;
namespace dg = bondlab::diagnosis;

struct DiagnoseCommandOptions {
  std::string data;
  std::string effects = "all";
  std::string json;
  std::string html;
  std::string out;
  int max_effects = dg::DiagnoseOptions{}.max_effects;
  bool plots = true;
};

// 1. How far: the base law's misfit overall and per test, and the outlier tests left out.
void print_how_far(std::ostream& out, const cal::Dataset& measured, const dg::Diagnosis& d) {
  const auto& data = d.data;  // without the outlier tests, which the per-test figures follow
  // One σ throughout (the rms noise of the dataset), as in the verdict; the per-test figure follows.
  fmt::print(
      out,
      "1. How far: the base law misses by rmse {:.4g} N = {:.2f} σ, measurement noise σ = {:.4g} N (rms, "
      "from the data);\n   in each test's own noise units the misfit is {:.2f} (rms)\n",
      d.base.rmse, d.noise_rms > 0.0 ? d.base.rmse / d.noise_rms : 0.0, d.noise_rms, d.base.rmse_in_noise);
  fmt::print(out, "   {:<12} {:<12} {:>9} {:>10} {:>9} {:>8}\n", "test", "type", "F_n[kN]", "rmse[N]",
             "noise[N]", "rmse/σ");
  for (std::size_t t = 0; t < data.tests.size(); ++t) {
    const auto& fit = d.base.fit.tests[t];
    fmt::print(out, "   {:<12} {:<12} {:9.3f} {:10.4g} {:9.4g} {:8.2f}\n", fit.test_id,
               cl::to_string(data.tests[t].type()), data.tests[t].normal_force() / 1e3, d.base.test_rmse[t],
               d.noise[t], fit.sigma > 0 ? d.base.test_rmse[t] / fit.sigma : 0.0);
  }
  for (const auto& o : d.outliers) {
    fmt::print(out, "   {:<12} {:<12} {:9.3f}   OUTLIER, left out: {}\n", o.test_id,
               cl::to_string(measured.tests[o.index].type()), measured.tests[o.index].normal_force() / 1e3,
               o.describe());
  }
}

// 2. Where: the base law's segments, worst first, the flagged ones in words, the patterns.
void print_where(std::ostream& out, const dg::Diagnosis& d) {
  out << "\n2. Where (segments, worst first; * = systematic: ≥ 3σ, runs z ≤ -3, consistent across "
         "specimens;\n   envelope_peak: the tests' peaks against the law's strength, n = tests, σ = their "
         "replicate scatter of "
      << std::to_string(100.0 * d.peak_scatter).substr(0, 4) << " % ⊕ the peak's own error)\n";
  fmt::print(out, "   {:<36} {:>6} {:>10} {:>8} {:>10} {:>8} {:>8}\n", "segment", "n", "rmse[N]", "rmse/σ",
             "bias[N]", "runs z", "agree t");
  std::size_t shown = 0;
  for (const auto& s : d.base.segments) {
    if (++shown > 20 && !s.systematic) continue;
    fmt::print(out, " {} {:<36} {:6} {:10.4g} {:8.2f} {:+10.4g} {:8.1f} {:8.1f}\n", s.systematic ? "*" : " ",
               dg::segment_label(s), s.n, s.rmse, s.rmse_in_noise(), s.bias, s.runs_z, s.consistency_t);
  }
  bool any = false;
  for (const auto& s : d.base.segments) {
    if (!s.systematic) continue;
    if (!any) out << "   flagged:\n";
    any = true;
    out << "   - " << dg::describe(s) << "\n";
  }
  if (!any) out << "   no segment is systematically off: what remains is noise and specimen scatter\n";
  for (const auto& p : d.patterns) out << "   pattern: " << p << "\n";
}

// 3. Which effect: every step of the forward selection, its candidates ranked. "there": ΔBIC where the
// candidate and the selection so far differ, both refitted there (where_they_differ.hpp), for the
// candidates the flagged segments alone do not support.
void print_which(std::ostream& out, const dg::Diagnosis& d) {
  out << "\n3. Which effect (each fitted as a nested extension; ΔBIC < -10 is clear support)\n";
  for (std::size_t k = 0; k < d.steps.size(); ++k) {
    const auto& step = d.steps[k];
    out << "   step " << k + 1 << (k == 0 ? " (on the base law)" : " (on the selection so far)") << ":\n";
    fmt::print(out, "   {:<26} {:>10} {:>10} {:>10} {:>8} {:>9} {:>9}  \n", "effect", "ΔBIC", "ΔAIC",
               "rmse[N]", "rmse/σ", "explains", "there");
    for (std::size_t i = 0; i < step.candidates.size(); ++i) {
      const auto& c = step.candidates[i];
      const std::string there = c.where_they_differ && !c.where_they_differ->segments.empty()
                                    ? fmt::format("{:.1f}", c.where_they_differ->delta_bic)
                                    : "-";
      fmt::print(out, "   {:<26} {:10.1f} {:10.1f} {:10.4g} {:8.2f} {:8.0f}% {:>9}  {}\n", c.effect->name(),
                 c.delta_bic, c.delta_aic, c.model.rmse, d.noise_rms > 0.0 ? c.model.rmse / d.noise_rms : 0.0,
                 100.0 * std::max(c.explained, 0.0), there,
                 step.chosen && *step.chosen == i ? "<- selected" : (c.supported ? "supported" : ""));
    }
  }
}

void print_report(std::ostream& out, const cal::Dataset& measured, const dg::Diagnosis& d) {
  fmt::print(out, "bondlab diagnose {} — {} tests, {} samples ({:.2f} s)\n\n", measured.source,
             measured.tests.size(), measured.sample_count(), d.seconds);
  if (d.stride > 1) {
    out << "   densely logged: compared on one sample in " << d.stride << " of the longest tests ("
        << d.samples_compared << " of " << d.samples_measured << " samples, each test's failure kept),\n"
        << "   the resolution the verdict is stated at whatever the logging rate "
           "(calibration/decimate.hpp)\n\n";
  }
  print_how_far(out, measured, d);
  print_where(out, d);
  print_which(out, d);
  out << "\nVerdict: " << d.verdict << "\n";
}

void write_outputs(const std::filesystem::path& dir, const cal::Dataset& data, const dg::Diagnosis& d,
                   bool plots) {
  std::filesystem::create_directories(dir);
  std::set<std::pair<std::size_t, std::size_t>> flagged;  // (test, sample)
  std::vector<std::string> branch_of_sample;
  const auto staged = cal::analyse_dataset(data);
  for (const auto& s : d.base.segments) {
    if (!s.systematic) continue;
    for (const auto t : s.test_indices) {
      for (const auto& b : staged[t].segments.branches()) {
        if (b.kind != s.branch) continue;
        for (std::size_t i = b.range.begin; i < b.range.end; ++i) flagged.insert({t, i});
      }
    }
  }
  write_file_atomically(dir / "diagnosis_curves.csv", [&](std::ostream& out) {
    out << "test_id,test_type,normal_force_N,displacement_m,measured_N,base_model_N,final_model_N,branch,"
           "flagged\n";
    for (std::size_t t = 0; t < data.tests.size(); ++t) {
      const auto& c = data.tests[t].curve;
      for (std::size_t i = 0; i < c.force.size(); ++i) {
        const auto branch = staged[t].segments.branch_at(i);
        fmt::print(out, "{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{}\n", c.test_id,
                   cl::to_string(c.type), c.normal_force, c.displacement[i], c.force[i],
                   d.base.fit.tests[t].model[i], d.final_model.fit.tests[t].model[i],
                   branch ? cl::to_string(*branch) : "", flagged.contains({t, i}) ? 1 : 0);
      }
    }
  });
  write_file_atomically(dir / "ranking.csv", [&](std::ostream& out) {
    out << "effect,delta_bic,delta_aic,rmse_N,explained_share,supported\n";
    if (d.steps.empty()) return;
    for (const auto& c : d.steps.front().candidates) {
      out << c.effect->name() << "," << c.delta_bic << "," << c.delta_aic << "," << c.model.rmse << ","
          << c.explained << "," << (c.supported ? 1 : 0) << "\n";
    }
  });
  if (!plots) return;
  const std::string curves = gnuplot_quote(dir / "diagnosis_curves.csv");
  const std::size_t n = data.tests.size();
  const std::size_t columns = std::min<std::size_t>(4, n);
  const std::size_t rows = (n + columns - 1) / columns;
  const std::string final_label = d.missing_effects.empty() ? "" : "base + selected effects";
  auto grid = [&](const std::string& title, const std::string& body) {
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
  };
  const std::string sel = "strcol(1) eq '@ID@'";
  std::string body =
      "set ylabel 'force [kN]' font ',8'\nplot " + curves + " skip 1 using ($4*1e3):(" + sel +
      " ? $5/1e3 : NaN) with points pt 7 ps 0.2 lc rgb '#999999' title 'measured', " + curves +
      " skip 1 using ($4*1e3):(" + sel +
      " && $9 == 1 ? $5/1e3 : NaN) with points pt 7 ps 0.3 lc rgb '#d62728' title 'flagged', " + curves +
      " skip 1 using ($4*1e3):(" + sel + " ? $6/1e3 : NaN) with lines lw 2 lc rgb '#1f77b4' title 'base law'";
  if (!final_label.empty()) {
    body += ", " + curves + " skip 1 using ($4*1e3):(" + sel +
            " ? $7/1e3 : NaN) with lines lw 2 dt 2 lc rgb '#2ca02c' title '" + final_label + "'";
  }
  render_png(dir / "curves.png", grid("measured vs model; flagged segments in red", body),
             350 * static_cast<int>(columns), 280 * static_cast<int>(rows) + 40);
  render_png(dir / "residuals.png",
             grid("residual (measured - base law) vs displacement",
                  "set ylabel 'residual [N]' font ',8'\nplot " + curves + " skip 1 using ($4*1e3):(" + sel +
                      " ? $5-$6 : NaN) with points pt 7 ps 0.2 lc rgb '#1f77b4' title 'base', " + curves +
                      " skip 1 using ($4*1e3):(" + sel +
                      " && $9 == 1 ? $5-$6 : NaN) with points pt 7 ps 0.3 lc rgb '#d62728' title 'flagged'" +
                      (final_label.empty()
                           ? std::string()
                           : ", " + curves + " skip 1 using ($4*1e3):(" + sel +
                                 " ? $5-$7 : NaN) with points pt 7 ps 0.2 lc rgb '#2ca02c' title 'final'")),
             350 * static_cast<int>(columns), 280 * static_cast<int>(rows) + 40);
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
  write_file_atomically(dir / "before_after.csv", [&](std::ostream& out) {
    out << "test_id,base_rmse_in_noise,final_rmse_in_noise\n";
    for (std::size_t t = 0; t < data.tests.size(); ++t) {
      const auto& b = d.base.fit.tests[t];
      const auto& f = d.final_model.fit.tests[t];
      out << b.test_id << "," << (b.sigma > 0 ? d.base.test_rmse[t] / b.sigma : 0.0) << ","
          << (f.sigma > 0 ? d.final_model.test_rmse[t] / f.sigma : 0.0) << "\n";
    }
  });
  const std::string before_after = gnuplot_quote(dir / "before_after.csv");
  render_png(
      dir / "before_after.png",
      "set title 'rmse per test in units of the noise: base law vs " +
          (final_label.empty() ? std::string("base law (no effect selected)") : final_label) +
          "'\nset style data histograms\nset style histogram cluster gap 1\nset style fill solid 0.7\n"
          "set xtics rotate by -45 font ',8' noenhanced\nset grid y\nset logscale y\nset ylabel 'rmse / "
          "σ'\nplot " +
          before_after +
          " skip 1 using 2:xtic(1) title 'base', '' skip 1 using 3 title 'final', 1 with lines dt 2 lc rgb "
          "'black' title 'noise'\n",
      1100, 600);
}

int run_diagnose(const DiagnoseCommandOptions& options) {
  if (!options.out.empty()) check_output_directory(options.out, "--out");  // before the long search
  if (!options.html.empty()) html::check_page_path(options.html, "--html");
  // One writer per directory (common/output_lock.hpp); a directory it had to create goes again with
  // the lock when nothing was written into it.
  std::optional<OutputLock> lock;
  if (!options.out.empty()) lock.emplace(options.out);
  const auto data = cal::load_rod_csv(options.data);
  for (const auto& column : data.unknown_columns) {
    std::cerr << "bondlab diagnose: note: column '" << column.name << "' (column " << column.column
              << ") is not part of the rod CSV contract; kept as metadata\n";
  }
  for (const auto& warning : data.warnings) std::cerr << "bondlab diagnose: WARNING: " << warning << "\n";
  dg::DiagnoseOptions diagnose_options;
  diagnose_options.effects = options.effects == "all" ? std::vector<std::string>{}
                                                      : cl::parse_effect_list(options.effects, "--effects");
  diagnose_options.max_effects = options.max_effects;
  const auto d = dg::diagnose(data, diagnose_options);
  print_report(std::cout, data, d);
  if (!options.json.empty()) write_json_file(options.json, dg::to_json(d));
  if (!options.html.empty()) html::write_page(options.html, dg::diagnosis_html(data, d));
  if (!options.out.empty()) {
    // diagnosis.json, the CSVs and plots appear together or not at all (common/output_set.hpp).
    OutputSet outputs(options.out);
    write_json_file(outputs.staging() / "diagnosis.json", dg::to_json(d));
    write_outputs(outputs.staging(), d.data, d, options.plots);
    outputs.commit();
  }
  return kExitOk;
}

Command make_diagnose_command(CLI::App& parent) {
  auto options = std::make_shared<DiagnoseCommandOptions>();
  auto* app = parent.add_subcommand(
      "diagnose",
      "Compare the base law with measured rod curves: how far, where, and which effect is missing");
  app->add_option("DATA", options->data, "rod CSV file (see DESIGN.md: test_id,test_type,normal_force_N,...)")
      ->required();
  app->add_option("--effects", options->effects,
                  "candidate effects: all, or a comma-separated list (bondlab effects)")
      ->capture_default_str();
  app->add_option("--json", options->json, "write the diagnosis as JSON to this file");
  app->add_option("--html", options->html,
                  "write the diagnosis as one self-contained HTML page (curves, flagged segments, ranking)");
  app->add_option("--out", options->out,
                  "directory for plots and CSV (curves, residuals, ranking, before/after)");
  app->add_option("--max-effects", options->max_effects, "most effects the forward selection may add")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  app->add_flag("!--no-plots", options->plots, "do not draw PNG plots");
  return {app, [options] { return run_diagnose(*options); }};
}

const bool registered = register_command(30, make_diagnose_command);
}  // namespace

}  // namespace bondlab::app
