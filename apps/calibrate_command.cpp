// bondlab calibrate — fit the bond law to measured rod curves (Ceres), with uncertainty.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/outliers.hpp"
#include "bondlab/calibration/report.hpp"
#include "bondlab/calibration/rotation_fit.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/distributions.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/parameters.hpp"
#include "bondlab/diagnosis/diagnose.hpp"
#include "command.hpp"
#include "rod_output.hpp"
#ifdef BONDLAB_HAVE_SPECIMEN
#include "bondlab/specimen/calibration.hpp"
#endif

namespace bondlab::app {
namespace {

void add_specimen_scatter(contactlaw::LawFile& law, nlohmann::json& report,
                          const calibration::Dataset& dataset, const calibration::CalibrationResult& result);

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;

struct CalibrateOptions {
  std::string data;
  std::string out;
  std::vector<std::string> fix;
  std::vector<std::string> free;
  int bootstrap = 0;
  std::string effects;  // comma-separated effect names
  std::uint64_t seed = 1;
  bool plots = true;
  // --triaxial: the specimen-level calibration (docs/specimen.md)
  std::string triaxial, campaign, html;
  int generations = 6;
  std::optional<int> population;
  int jobs = 1;
  std::optional<int> threads_per_run;
  bool progress = true;
  std::int64_t kill_at_step = -1;
  std::optional<std::size_t> kill_run;
  std::optional<int> kill_generation;
};

units::Dimension dimension_of(std::string_view name) {
  if (name.starts_with("k_")) return units::Dimension::stiffness;
  if (name.starts_with("R_")) return units::Dimension::force;
  return units::Dimension::dimensionless;
}

// `curves`: the fit whose model curves are written (the law with effects when it was fitted).
void write_curves(const std::filesystem::path& dir, const cal::Dataset& data, const cal::CalibrationResult& r,
                  const cal::JointFitResult& curves) {
  write_file_atomically(dir / "fitted_curves.csv", [&](std::ostream& out) {
    // A moment view (rotation tests) holds rotation [rad] and moment [N*m] in these columns.
    out << "test_id,displacement_m,measured_N,model_N\n";
    char line[160];
    for (std::size_t t = 0; t < data.tests.size(); ++t) {
      const auto& c = data.tests[t].curve;
      for (std::size_t i = 0; i < c.force.size(); ++i) {
        std::snprintf(line, sizeof line, ",%.10g,%.10g,%.10g\n", c.displacement[i], c.force[i],
                      curves.tests[t].model[i]);
        out << c.test_id << line;
      }
    }
  });
  // Envelope from just above -R_tb to beyond the largest shear normal force, with its 95 % band.
  double f_max = 0.0;
  for (const auto& p : r.staged.shear_peaks) f_max = std::max(f_max, p.normal_force);
  const double f_min = -0.99 * r.parameters.R_tb;
  f_max = std::max(1.25 * f_max, 1.0);
  const double z95 = distributions::normal_quantile(0.975);
  write_file_atomically(dir / "envelope_fit.csv", [&](std::ostream& out) {
    out << "normal_force_N,peak_N,ci95_low_N,ci95_high_N\n";
    for (int i = 0; i <= 200; ++i) {
      const double f_n = f_min + (f_max - f_min) * i / 200.0;
      const auto e = cal::fitted_envelope(r.joint, f_n);
      out << f_n << "," << e.peak << "," << e.peak - z95 * e.standard_error << ","
          << e.peak + z95 * e.standard_error << "\n";
    }
  });
  write_file_atomically(dir / "shear_peaks.csv", [&](std::ostream& out) {
    out << "normal_force_N,peak_N\n";
    for (const auto& p : r.staged.shear_peaks) out << p.normal_force << "," << p.peak << "\n";
  });
}

void draw_plots(const std::filesystem::path& dir, const cal::Dataset& data) {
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

// A fit that ends in NaN or infinity (data of absurd magnitude) has calibrated nothing: no law file.
void require_finite_fit(const cal::Dataset& dataset, const cal::CalibrationResult& result) {
  std::string bad;
  for (const auto name : cl::kParameterNames) {
    const double value = cl::get_parameter(result.parameters, name);
    const bool allowed_infinite = name == "R_cb" && value == std::numeric_limits<double>::infinity();
    if (!std::isfinite(value) && !allowed_infinite)
      bad += " " + std::string(name) + " = " + std::to_string(value);
  }
  if (!std::isfinite(result.joint.rmse)) bad += " rmse = " + std::to_string(result.joint.rmse);
  if (!std::isfinite(result.joint.aic)) bad += " AIC = " + std::to_string(result.joint.aic);
  if (!bad.empty()) {
    throw InputError(
        {dataset.source, 0, 0},
        "the fit produced non-finite values (" + bad.substr(1) +
            "): these data cannot be calibrated; check their units and magnitudes. No law written");
  }
}

int run_calibrate(const CalibrateOptions& options) {
  if (!options.html.empty())
    throw InputError(
        "--html: the HTML page of a fit is made with --triaxial; for rod curves, `bondlab diagnose "
        "DATA --html FILE` reports the fit with its misfits");
  if (!options.out.empty()) check_output_directory(options.out, "--out");  // before the fit
  // One writer per directory (common/output_lock.hpp); a directory it had to create goes again with
  // the lock when nothing was written into it.
  std::optional<OutputLock> lock;
  if (!options.out.empty()) lock.emplace(options.out);
  cal::CalibrationOptions calibration;
  for (const auto& item : options.fix) {
    const auto equals = item.find('=');
    if (equals == std::string::npos) throw InputError("--fix: expected NAME=VALUE, got '" + item + "'");
    const std::string name = item.substr(0, equals);
    const std::string value = item.substr(equals + 1);
    // NAME=FACTOR*OTHER (or FACTORxOTHER written "1.66R_tb") ties NAME to another parameter: Eq. 2's
    // R_s0 = 1.66 R_tb is --fix R_s0=1.66*R_tb.
    bool tied = false;
    for (const auto other : cl::kParameterNames) {
      if (value.size() > other.size() && value.ends_with(other)) {
        std::string factor = value.substr(0, value.size() - other.size());
        while (!factor.empty() && (factor.back() == '*' || factor.back() == ' ')) factor.pop_back();
        const auto number = factor.empty() ? std::optional<double>(1.0) : units::parse_number(factor);
        if (!number) throw InputError("--fix " + item + ": expected NAME=VALUE or NAME=FACTOR*OTHER");
        calibration.tie[name] = {std::string(other), *number};
        tied = true;
        break;
      }
    }
    if (tied) continue;
    // "inf" has no unit: R_cb = inf means the bond never crushes.
    calibration.fix[name] = value == "inf" ? std::numeric_limits<double>::infinity()
                                           : units::parse_quantity(value, dimension_of(name));
    if (const auto problem = cl::implausible_parameter(name, calibration.fix[name])) {
      throw InputError({"--fix " + item, 0, 0}, *problem);
    }
  }
  for (const auto& name : options.free) calibration.free.insert(name);
  calibration.bootstrap = options.bootstrap;
  calibration.seed = options.seed;

  // Everything is read and checked before anything is written: bad input leaves no output behind.
  const auto dataset = cal::load_rod_csv(options.data);
  std::vector<const cl::Effect*> effects;
  for (const auto& name : cl::parse_effect_list(options.effects, "--effects")) {
    effects.push_back(cl::EffectRegistry::instance().find(name));
  }
  std::string effect_names = options.effects;
  const bool rotation_data = cal::has_rotation_tests(dataset);
  if (rotation_data &&
      std::none_of(effects.begin(), effects.end(), [](const cl::Effect* e) { return e->uses_rotation(); })) {
    // The base law has no moment: fitted alone it would leave every moment unexplained and its
    // parameters nothing to say about them. Rotation data ask for the rolling direction; the
    // complete model's bond_rolling is the paper's (--effects rolling_friction,... to choose another).
    effects.push_back(cl::EffectRegistry::instance().find("bond_rolling"));
    effect_names += std::string(effect_names.empty() ? "" : ",") + "bond_rolling";
    std::cout << "the data hold rotation tests: the law is fitted with bond_rolling (the base law has no "
                 "moment)\n";
  }
  for (const auto& warning : dataset.warnings) std::cerr << "bondlab calibrate: WARNING: " << warning << "\n";
  const auto result = cal::calibrate(dataset, calibration);
  require_finite_fit(dataset, result);
  cal::print_summary(std::cout, dataset, result);
  auto law = cal::fitted_law_file(dataset, result);
  auto report = cal::report_json(dataset, result);
  // Tests that disagree with their replicates are named, not dropped: the calibration is of the data
  // as given (`bondlab diagnose` leaves them out of its search).
  report["outlier_tests"] = nlohmann::json::array();
  for (const auto& outlier : cal::find_outliers(dataset, result.staged.tests)) {
    std::cout << "outlier test (kept in the fit; check the specimen): " << outlier.describe() << "\n";
    report["outlier_tests"].push_back({{"test_id", outlier.test_id},
                                       {"feature", outlier.feature},
                                       {"deviation", outlier.deviation},
                                       {"robust_z", outlier.robust_z},
                                       {"description", outlier.describe()}});
  }
  add_specimen_scatter(law, report, dataset, result);
  if (!dataset.warnings.empty()) {
    // The law carries the doubts about its data: it is not presented as calibrated without them.
    report["warnings"] = dataset.warnings;
    std::string joined;
    for (const auto& warning : dataset.warnings) joined += (joined.empty() ? "" : "; ") + warning;
    law.provenance["data_warnings"] = joined;
  }
  std::optional<cal::JointFitResult> extended_fit;
  if (!effects.empty()) {
    // The base law extended by the named effects, refitted together (docs/effects.md).
    // bond_rolling starts from what the torsion curves say by themselves (rotation_fit.hpp).
    std::vector<std::vector<double>> starts(effects.size());
    for (std::size_t e = 0; e < effects.size(); ++e) {
      if (effects[e]->name() != "bond_rolling") continue;
      if (auto staged = cal::staged_rolling(dataset, result.staged.tests, result.parameters.R_tb))
        starts[e] = std::move(*staged);
    }
    const auto extended = calibration::fit_with_effects(dataset, result, effects, {}, starts);
    extended_fit = extended.fit;
    auto uncertainty = cal::summarise_uncertainty(extended.fit);
    cal::widen_rolling_to_profile(dataset, result.staged.tests, extended.fit, uncertainty);
    std::cout << "\nwith effects (base parameters refitted with them): rmse " << result.joint.rmse << " N -> "
              << extended.fit.rmse << " N\n";
    nlohmann::json effect_json = nlohmann::json::object();
    for (const auto& p : uncertainty.parameters) {
      char line[240];
      if (p.standard_error && p.ci95_low && p.ci95_high) {
        std::snprintf(line, sizeof line, "  %-34s %-14.6g ± %-10.3g 95 %% [%.6g, %.6g] %s\n", p.name.c_str(),
                      p.value, *p.standard_error, *p.ci95_low, *p.ci95_high, p.unit.c_str());
      } else if (p.standard_error) {
        std::snprintf(line, sizeof line, "  %-34s %-14.6g ± %.3g\n", p.name.c_str(), p.value,
                      *p.standard_error);
      } else {
        std::snprintf(line, sizeof line, "  %-34s %-14.6g (not estimated)\n", p.name.c_str(), p.value);
      }
      std::cout << line;
      if (p.name.find('.') != std::string::npos) {
        const auto optional = [](const std::optional<double>& v) {
          return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
        };
        effect_json[p.name] = {{"value", p.value},
                               {"unit", p.unit},
                               {"stderr", optional(p.standard_error)},
                               {"ci95", {optional(p.ci95_low), optional(p.ci95_high)}},
                               {"note", p.note}};
      }
    }
    law.parameters = extended.parameters;
    law.effects = cl::effects_table(extended.effects);
    law.description += " + effects: " + effect_names;
    report["effects"] = effect_json;
    report["rmse_N"]["with_effects"] = extended.fit.rmse;
  }
  if (!options.out.empty()) {
    // law.toml appears only together with its report and curves (common/output_set.hpp).
    OutputSet outputs(options.out);
    const auto& dir = outputs.staging();
    cl::write_law_file(dir / "law.toml", law);
    write_json_file(dir / "report.json", report);
    write_curves(dir, dataset, result, extended_fit ? *extended_fit : result.joint);
    if (result.bootstrap) cal::write_bootstrap_laws_csv(dir / "bootstrap_laws.csv", *result.bootstrap);
    if (options.plots) draw_plots(dir, dataset);
    outputs.commit();
    std::cout << "wrote " << options.out
              << "/{law.toml, report.json, fitted_curves.csv, envelope_fit.csv, shear_peaks.csv"
              << (result.bootstrap ? ", bootstrap_laws.csv" : "")
              << (options.plots ? ", fitted_curves.png, envelope.png" : "") << "}\n";
  }
  return result.joint.converged ? kExitOk : kExitFailure;
}

}  // namespace

namespace {
// The scatter of the strengths between replicate specimens (the peaks' pooled relative scatter,
// robust to a defective specimen) goes into the law as strength_scatter, lognormal with that cv:
// the DEM's bonds then scatter as the rods did. Without replicates nothing is written.
void add_specimen_scatter(cl::LawFile& law, nlohmann::json& report, const cal::Dataset& dataset,
                          const cal::CalibrationResult& result) {
  const double cv = cal::replicate_scatter(dataset, result.staged.tests, "peak");
  if (!(cv > 0.0) || law.effects.count("strength_scatter")) return;
  const double written = std::min(cv, 3.0);  // the effect's bound
  law.effects["strength_scatter"] = {{"distribution", 0.0}, {"cv", written}, {"seed", 1.0}};
  law.provenance["strength_scatter"] =
      "cv = the replicate specimens' pooled relative scatter of the peak strengths (robust, calibrate)";
  report["specimen_scatter"] = {{"peak_cv", cv},
                                {"written_as", "strength_scatter: lognormal, cv " + std::to_string(written)},
                                {"definition",
                                 "pooled relative scatter of the peak strengths between replicate specimens "
                                 "(1.4826 x the median relative deviation from each condition's mean)"}};
  std::cout << "specimen scatter of the strengths: cv " << cv
            << " (replicates), written to law.toml as strength_scatter (lognormal; rodtest --specimens N "
               "draws N specimens, the DEM one strength per bond)\n";
}

// calibrate --triaxial: the DEM's parameters fitted to measured triaxial curves (the specimen library).
int run_triaxial_calibration(const CalibrateOptions& options) {
#ifdef BONDLAB_HAVE_SPECIMEN
  if (!options.data.empty())
    throw InputError("calibrate: give either rod curves (DATA) or --triaxial MEASURED.csv, not both");
  if (options.campaign.empty())
    throw InputError("--triaxial needs --campaign C.toml (samples, law, run settings)");
  if (options.out.empty()) throw InputError("--triaxial needs --out DIR (its generations are kept there)");
  if (!options.fix.empty() || options.bootstrap > 0 || !options.effects.empty())
    throw InputError(
        "--fix, --bootstrap and --effects are options of the rod calibration; with --triaxial, "
        "fixed values go into the campaign file and the free ones into --free KEY=LO:HI");
  specimen::CalibrationOptions o;
  o.measured = options.triaxial;
  o.campaign = options.campaign;
  o.out = options.out;
  o.free = options.free;
  o.plots = options.plots;
  o.html = options.html;
  o.fit.generations = options.generations;
  o.fit.population = options.population;
  o.fit.seed = static_cast<unsigned>(options.seed);
  o.fit.runs.jobs = options.jobs;
  o.fit.runs.threads_per_run = options.threads_per_run;
  o.fit.runs.progress = options.progress;
  o.fit.runs.plots = false;
  o.fit.runs.kill_at_step = options.kill_at_step;
  o.fit.runs.kill_run = options.kill_run;
  o.fit.kill_generation = options.kill_generation;
  (void)specimen::calibrate_specimens(o, std::cout);
  return kExitOk;
#else
  (void)options;
  throw InputError("--triaxial: this bondlab was built without the DEM (the specimen library)");
#endif
}

void add_triaxial_options(CLI::App* app, CalibrateOptions& o) {
  const std::string group = "specimen-level calibration (--triaxial)";
  app->add_option(
         "--triaxial", o.triaxial,
         "measured triaxial curves (CSV: sigma3_kPa, axial_strain, q_kPa, volumetric_strain): fit the DEM's "
         "--free parameters to them (docs/specimen.md)")
      ->check(CLI::ExistingFile)
      ->group(group);
  app->add_option("--campaign", o.campaign,
                  "campaign file: the samples with their replicate seeds, the law, the run "
                  "settings (its sigma3 axis, if any, must match the measured curves)")
      ->check(CLI::ExistingFile)
      ->group(group);
  app->add_option("--html", o.html,
                  "also write the fit as one self-contained HTML page: curves, misfit segments, fitted "
                  "values, rmse per segment, the search's history")
      ->group(group);
  app->add_option("--generations", o.generations, "CMA-ES generations after generation 0 (default 6)")
      ->check(CLI::Range(0, 1000))
      ->group(group);
  app->add_option("--population", o.population, "candidates per generation (default max(5, 4 + 3 ln d))")
      ->check(CLI::Range(5, 1000))
      ->group(group);
  app->add_option("--jobs", o.jobs, "DEM runs at once (default 1)")->check(CLI::Range(1, 4096))->group(group);
  app->add_option("--threads-per-run", o.threads_per_run, "OpenMP threads of each run")->group(group);
  app->add_flag("!--no-progress", o.progress, "no progress display")->group(group);
  app->add_option("--kill-at-step", o.kill_at_step, "testing aid")->group("");
  app->add_option("--kill-run", o.kill_run, "testing aid")->group("");
  app->add_option("--kill-generation", o.kill_generation, "testing aid")->group("");
}

Command make_calibrate_command(CLI::App& parent) {
  auto options = std::make_shared<CalibrateOptions>();
  auto* app =
      parent.add_subcommand("calibrate", "Fit the bond law to measured rod curves (CSV), with uncertainty");
  app->add_option("data", options->data,
                  "rod test CSV (test_id,test_type,normal_force_N,displacement_m,force_N); or --triaxial");
  app->add_option("--out", options->out,
                  "output directory: law.toml, report.json, fitted curves and PNG plots");
  app->add_option("--fix", options->fix,
                  "hold a parameter, NAME=VALUE with unit (e.g. m=1, R_cb=64kN); repeatable");
  app->add_option(
      "--free", options->free,
      "fit a parameter the calibration would hold (e.g. R_cb); with --triaxial: KEY=LO:HI, a key of "
      "R_tb (rtb), the configuration (contact.mu, ...) or an effect (effects.NAME.PARAM); repeatable");
  app->add_option("--bootstrap", options->bootstrap,
                  "resample tests N times as a second uncertainty estimate")
      ->check(CLI::Range(0, 100000));
  app->add_option("--seed", options->seed, "seed of the bootstrap (of the search with --triaxial)")
      ->capture_default_str();
  add_triaxial_options(app, *options);
  app->add_option("--effects", options->effects,
                  "also fit the law extended by these effects (comma-separated, see 'bondlab effects'); "
                  "law.toml then carries them");
  app->add_flag("!--no-plots", options->plots, "do not draw PNG plots");
  return {app, [options] {
            if (!options->triaxial.empty()) return run_triaxial_calibration(*options);
            if (options->data.empty())
              throw InputError("calibrate: give the rod curves (DATA) or --triaxial MEASURED.csv");
            return run_calibrate(*options);
          }};
}

const bool registered = register_command(20, make_calibrate_command);
}  // namespace
}  // namespace bondlab::app
