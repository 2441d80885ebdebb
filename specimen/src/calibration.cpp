#include "bondlab/specimen/calibration.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "bondlab/campaign/mpi_queue.hpp"
#include "bondlab/campaign/runner.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/specimen/fit_html.hpp"
#include "bondlab/specimen/uncertainty.hpp"
#include "misfit_json.hpp"

namespace bondlab::specimen {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string number(double v) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.10g}", v);
}

std::string column(const FreeParameter& p) { return p.key + (p.unit.empty() ? "" : "_" + p.unit); }

// What the fit rests on: the start point and the fitted point's curves and misfits.
struct Outcome {
  const SpecimenSetup& setup;
  const FitResult& fit;
  Estimates estimates;
  CandidateRuns start_runs, fitted_runs;
  Misfit start, fitted;
  std::string fitted_note;  // when the fitted point's campaign failed
  std::size_t dem_runs = 0;
};

void write_history(const fs::path& file, const Outcome& o) {
  std::ostringstream out;
  out << "generation,candidate";
  for (const auto& p : o.setup.free) out << "," << column(p);
  out << ",status,objective,rmse_q_Pa,rmse_volumetric_strain,reason\n";
  for (const auto& e : o.fit.evaluations) {
    out << e.generation << "," << e.candidate;
    for (const double v : e.x) out << "," << number(v);
    double sq = 0.0, sv = 0.0;
    std::size_t n = 0;
    for (const auto& s : e.misfit.segments)
      if (s.segment == campaign::TriaxialSegment::all && s.points > 0) {
        sq += s.rmse_q * s.rmse_q * static_cast<double>(s.points);
        sv += s.rmse_volumetric * s.rmse_volumetric * static_cast<double>(s.points);
        n += s.points;
      }
    std::string reason = e.reason;
    for (auto& c : reason)
      if (c == ',' || c == '\n' || c == '"') c = ';';
    out << "," << (e.ok ? "done" : "failed") << "," << (e.ok ? number(e.fitness) : "") << ","
        << (n ? number(std::sqrt(sq / static_cast<double>(n))) : "") << ","
        << (n ? number(std::sqrt(sv / static_cast<double>(n))) : "") << "," << reason << "\n";
  }
  write_file_atomically(file, [&](std::ostream& s) { s << out.str(); });
}

void write_segments(const fs::path& file, const Outcome& o) {
  std::ostringstream out;
  out << "point,sigma3_Pa,segment,points,rmse_q_Pa,rmse_volumetric_strain,z2_q,z2_volumetric_strain\n";
  for (const auto* which : {"start", "fitted"}) {
    const auto& m = std::string(which) == "start" ? o.start : o.fitted;
    for (const auto& s : m.segments)
      out << which << "," << number(s.sigma3) << "," << campaign::to_string(s.segment) << "," << s.points
          << "," << number(s.rmse_q) << "," << number(s.rmse_volumetric) << "," << number(s.z2_q) << ","
          << number(s.z2_volumetric) << "\n";
  }
  write_file_atomically(file, [&](std::ostream& s) { s << out.str(); });
}

void write_curves(const fs::path& file, const Outcome& o) {
  std::ostringstream out;
  out << "sigma3_Pa,axial_strain,measured_q_Pa,measured_volumetric_strain,start_q_Pa,start_volumetric_strain,"
         "fitted_q_Pa,fitted_volumetric_strain\n";
  for (std::size_t c = 0; c < o.setup.curves.size(); ++c) {
    const auto& m = o.setup.curves[c];
    const auto sq = mean_curve(m, o.start_runs.curves[c], false),
               sv = mean_curve(m, o.start_runs.curves[c], true);
    const auto fq = mean_curve(m, o.fitted_runs.curves[c], false),
               fv = mean_curve(m, o.fitted_runs.curves[c], true);
    for (std::size_t k = 0; k < m.q.size(); ++k)
      out << number(m.sigma3) << "," << number(m.axial_strain[k]) << "," << number(m.q[k]) << ","
          << number(m.volumetric_strain[k]) << "," << number(sq[k]) << "," << number(sv[k]) << ","
          << number(fq[k]) << "," << number(fv[k]) << "\n";
    out << "\n\n";  // a gnuplot data block per σ3
  }
  write_file_atomically(file, [&](std::ostream& s) { s << out.str(); });
}

void draw_figures(const fs::path& dir, const Outcome& o) {
  const std::string curves = gnuplot_quote(dir / "curves.csv");
  const std::size_t n = o.setup.curves.size();
  std::ostringstream script;
  script << "set datafile separator ','\nset multiplot layout 2," << n << "\nset key top left font ',9'\n";
  for (const bool volumetric : {false, true}) {
    for (std::size_t c = 0; c < n; ++c) {
      const int m = volumetric ? 4 : 3;
      const std::string scale = volumetric ? "100*" : "1e-3*";
      script << "set title 'sigma_3 = " << o.setup.curves[c].sigma3 / 1e3
             << " kPa'\nset xlabel 'axial strain [%]'\n"
             << "set ylabel '"
             << (volumetric ? "volumetric strain [%] (dilation > 0)" : "q = (sigma_1 - sigma_3)/2 [kPa]")
             << "'\nplot " << curves << " index " << c << " skip 1 using (100*$2):(" << scale << "$" << m
             << ") with points pt 7 ps 0.4 lc rgb '#606060' title 'measured', " << curves << " index " << c
             << " skip 1 using (100*$2):(" << scale << "$" << m + 2
             << ") with lines lw 1 dt 2 lc rgb '#3060c0' title 'start (box centre)', " << curves << " index "
             << c << " skip 1 using (100*$2):(" << scale << "$" << m + 4
             << ") with lines lw 2 lc rgb '#c00000' title 'fitted'\n";
    }
  }
  script << "unset multiplot\n";
  render_png(dir / "fitted_curves.png", script.str(), 420 * static_cast<int>(n) + 80, 760);
  const std::string history = gnuplot_quote(dir / "history.csv");
  const std::size_t objective = 3 + o.setup.free.size() + 1;
  render_png(dir / "history.png",
             "set datafile separator ','\nset logscale y\nset xlabel 'generation'\nset ylabel 'objective "
             "(sum of z^2)'\n"
             "set title 'every candidate of every generation (failed candidates left out)'\nplot " +
                 history + " skip 1 using ($1+0.05*$2):" + std::to_string(objective) +
                 " with points pt 7 lc rgb '#c00000' notitle\n",
             900, 600);
}

// The law of the fitted campaign's runs (R_tb, μ and stiffnesses of the paper-dem law, its effects).
contactlaw::LawFile fitted_law(const fs::path& fitted_dir, const Outcome& o,
                               const CalibrationOptions& options) {
  const auto plan = campaign::load_plan(fitted_dir / "campaign.toml", {}, {});
  const auto sample_file = campaign::sample_path(plan, fitted_dir, plan.runs.front().seed_index);
  const auto resolved = campaign::resolve_run(plan, plan.runs.front(), dem::read_sample(sample_file),
                                              sample_file.filename().string());
  auto law = resolved.law;
  law.name = "specimen-fit";
  law.description =
      "fitted to the triaxial curves of " + options.measured.string() + " (" + law.description + ")";
  law.provenance["measured"] = options.measured.string();
  law.provenance["campaign"] = options.campaign.string();
  for (std::size_t k = 0; k < o.setup.free.size(); ++k)
    law.provenance["fitted." + o.setup.free[k].key] = number(o.estimates.value[k]) + " [" +
                                                      number(o.estimates.low95[k]) + ", " +
                                                      number(o.estimates.high95[k]) + "] (95 %)";
  law.provenance["settings"] = "fitted_campaign.toml holds the run settings that reproduce the fit";
  return law;
}

json report_json(const Outcome& o, const CalibrationOptions& options) {
  json parameters = json::object();
  const auto& est = o.estimates;
  const auto& start = o.fit.evaluations.at(o.fit.start);
  for (std::size_t k = 0; k < o.setup.free.size(); ++k) {
    const auto& p = o.setup.free[k];
    parameters[p.key] = {{"estimate", est.value[k]},
                         {"value", est.value[k]},
                         {"unit", p.unit},
                         {"stderr", est.sd[k]},
                         {"ci95", {est.low95[k], est.high95[k]}},
                         {"ci95_is_confidence_interval", est.interval},
                         {"at_bound", est.at_bound[k]},
                         {"box", {p.low, p.high}},
                         {"start", start.x[k]}};
  }
  json names = json::array(), failed = json::array();
  for (const auto& p : o.setup.free) names.push_back(p.key);
  for (const auto& e : o.fit.evaluations) {
    if (e.ok) continue;
    json values = json::object();
    for (std::size_t k = 0; k < e.x.size(); ++k) values[o.setup.free[k].key] = e.x[k];
    failed.push_back({{"generation", e.generation},
                      {"candidate", e.candidate},
                      {"parameters", values},
                      {"reason", e.reason}});
  }
  const auto& best = o.fit.evaluations.at(o.fit.best);
  return {{"format", "bondlab-specimen-calibration/1"},
          {"source", options.measured.string()},
          {"campaign", options.campaign.string()},
          {"parameters", parameters},
          {"correlation", {{"names", names}, {"matrix", est.correlation}}},
          {"uncertainty",
           {{"method", est.method},
            {"estimate_from", est.estimate_from},
            {"points", est.points},
            {"covariance_scale", est.scale}}},
          {"objective",
           {{"start", start.fitness},
            {"best_evaluated", best.fitness},
            {"fitted", o.fitted.objective},
            {"terms", o.fitted.terms}}},
          {"rmse", {{"start", segments_json(o.start)}, {"fitted", segments_json(o.fitted)}}},
          {"fitted_note", o.fitted_note},
          {"search",
           {{"optimiser", "CMA-ES (pagmo2), unit box, bounds enforced"},
            {"generations", options.fit.generations},
            {"population", o.fit.population},
            {"seed", options.fit.seed},
            {"sigma0", options.fit.sigma0},
            {"evaluations", o.fit.evaluations.size()},
            {"dem_runs", o.dem_runs},
            {"replicates", o.setup.replicates()},
            {"failed_candidates", failed}}},
          {"noise_model", {{"replicates", o.fit.noise.replicates}}},
          {"reproduce", "bondlab campaign --config fitted_campaign.toml --out OTHER_DIR"}};
}

void print_segments(std::ostream& report, const Outcome& o) {
  report << "rmse per sigma3 and segment (q in kPa / eps_v in %), start point -> fitted:\n";
  for (std::size_t k = 0; k < o.start.segments.size() && k < o.fitted.segments.size(); ++k) {
    const auto& a = o.start.segments[k];
    const auto& b = o.fitted.segments[k];
    fmt::print(report,
               "  {:>8.1f} kPa {:<10} {:4} pts  q {:>9.3f} -> {:>9.3f}   eps_v {:>7.4f} -> {:>7.4f}\n",
               a.sigma3 / 1e3, campaign::to_string(a.segment), a.points, a.rmse_q / 1e3, b.rmse_q / 1e3,
               100 * a.rmse_volumetric, 100 * b.rmse_volumetric);
  }
}

void print_summary(std::ostream& report, const Outcome& o) {
  const auto& est = o.estimates;
  report << "\nfitted (" << est.estimate_from << "; " << est.method << ", " << est.points
         << " evaluations):\n";
  for (std::size_t k = 0; k < o.setup.free.size(); ++k) {
    const auto& p = o.setup.free[k];
    fmt::print(report, "  {:<32} {:>12.6g} {}  95 % [{:.6g}, {:.6g}]{}\n", p.key, est.value[k], p.unit,
               est.low95[k], est.high95[k], est.at_bound[k] ? "  (reaches the box)" : "");
  }
  for (std::size_t i = 0; i < o.setup.free.size(); ++i)
    for (std::size_t j = i + 1; j < o.setup.free.size(); ++j) {
      fmt::print(report, "  correlation {} / {}: {:.3f}\n", o.setup.free[i].key, o.setup.free[j].key,
                 est.correlation[i][j]);
    }
  fmt::print(report, "objective (sum of {} z^2 terms): start {:.4g} -> fitted {:.4g}\n", o.fitted.terms,
             o.fit.evaluations.at(o.fit.start).fitness, o.fitted.objective);
  print_segments(report, o);
}

// The fitted point as a campaign of its own (DIR/fitted/, with the measured curves on its figures).
void run_fitted(Outcome& o, const CalibrationOptions& options, std::ostream& report) {
  auto settings = options.fit.runs;
  settings.kill_at_step = -1;
  settings.measured = options.measured;
  settings.plots = options.plots;
  report << "the fitted values as a campaign of their own: " << (options.out / "fitted").string() << "\n";
  fs::create_directories(options.out / "fitted");
  std::ofstream log(options.out / "fitted" / "campaign.log", std::ios::app);  // the campaign's own report
  const auto runs =
      run_candidates(o.setup, {o.estimates.value}, options.out / "fitted", options.out, settings, log);
  o.fitted_runs = runs.candidates.at(0);
  if (o.fitted_runs.ok) {
    o.fitted = misfit(o.setup.curves, o.fitted_runs.curves, o.fit.noise, o.setup.residual_window);
    return;
  }
  // The fitted point's campaign failed: the best evaluated candidate stands in for it, said so.
  o.fitted_note = "the campaign at the fitted values failed (" + o.fitted_runs.reason +
                  "); the curves and rmse 'fitted' are the best evaluated candidate's";
  report << "WARNING: " << o.fitted_note << "\n";
  const auto& best = o.fit.evaluations.at(o.fit.best);
  const std::string name = fmt::format("{:03d}", best.generation);
  o.fitted_runs = read_candidates(o.setup, options.out / "generations" / name).at(best.candidate);
  o.fitted = best.misfit;
}

void check_not_under_mpi() {
  if (campaign::launcher_ranks() > 0)
    throw InputError(
        "calibrate --triaxial runs its generations' campaigns in this process (--jobs N); under an MPI "
        "launcher "
        "run each generation's campaign instead: `mpirun -n K bondlab campaign --config DIR/generations/NNN/"
        "campaign.toml --out DIR/generations/NNN`, then calibrate again, which reads it back "
        "(docs/specimen.md)");
}

}  // namespace

CalibrationSummary calibrate_specimens(const CalibrationOptions& options, std::ostream& report) {
  check_not_under_mpi();
  check_output_directory(options.out, "--out");
  if (!options.html.empty()) html::check_page_path(options.html, "--html");  // before hours of runs
  const auto setup = load_setup(options.measured, options.campaign, options.free);
  const OutputLock lock(options.out);
  report << "bondlab calibrate --triaxial: " << setup.curves.size() << " measured curves, "
         << setup.free.size() << " free parameters, " << setup.replicates()
         << " replicate sample(s) per candidate\n";
  if (setup.replicates() < 2)
    report << "WARNING: one sample per candidate: the scatter between specimens is not measured, the noise "
              "model "
              "has only the measurement noise and the resolution floor, and the intervals are too narrow\n";
  const auto fit = run_fit(setup, options.fit, options.out, report);
  Outcome o{setup, fit, estimate_parameters(setup, fit), {}, {}, {}, {}, {}, 0};
  o.start_runs = read_candidates(setup, options.out / "generations" / "000").at(0);
  o.start = fit.evaluations.at(fit.start).misfit;
  run_fitted(o, options, report);
  o.dem_runs = (fit.evaluations.size() + 1) * setup.replicates() * setup.curves.size();
  print_summary(report, o);

  OutputSet outputs(options.out);
  const auto& dir = outputs.staging();
  write_file_atomically(dir / "report.json",
                        [&](std::ostream& s) { s << report_json(o, options).dump(2) << "\n"; });
  contactlaw::write_law_file(dir / "law.toml", fitted_law(options.out / "fitted", o, options));
  fs::copy_file(options.out / "fitted" / "campaign.toml", dir / "fitted_campaign.toml");
  write_history(dir / "history.csv", o);
  write_segments(dir / "rmse_segments.csv", o);
  write_curves(dir / "curves.csv", o);
  if (options.plots) draw_figures(dir, o);
  outputs.commit();
  report << "wrote " << options.out.string()
         << "/{report.json, law.toml, fitted_campaign.toml, history.csv, rmse_segments.csv, curves.csv"
         << (options.plots ? ", fitted_curves.png, history.png" : "") << "}, generations/ and fitted/ ("
         << o.dem_runs << " DEM runs)\n";
  if (!options.html.empty()) {
    html::write_page(options.html,
                     specimen_fit_html({setup, fit, o.estimates, o.start_runs.curves, o.fitted_runs.curves,
                                        o.start, o.fitted, o.fitted_note}));
    report << "wrote " << options.html.string() << " (the fit as one HTML page)\n";
  }
  CalibrationSummary summary;
  for (const auto& p : setup.free) summary.keys.push_back(p.key);
  summary.estimate = o.estimates.value;
  summary.low95 = o.estimates.low95;
  summary.high95 = o.estimates.high95;
  summary.objective_start = o.start.objective;
  summary.objective_fitted = o.fitted.objective;
  summary.dem_runs = o.dem_runs;
  for (const auto& e : fit.evaluations) summary.failed_candidates += e.ok ? 0 : 1;
  return summary;
}

}  // namespace bondlab::specimen
