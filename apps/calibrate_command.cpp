// bondlab calibrate — fit the bond law to measured rod curves (Ceres), with uncertainty.
#include <iostream>
#include <memory>
#include <optional>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/rod_calibration.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "command.hpp"
#include "specimen_search_flags.hpp"
#ifdef BONDLAB_HAVE_SPECIMEN
#include "bondlab/specimen/calibration.hpp"
#endif

namespace bondlab::app {
namespace {

namespace cal = bondlab::calibration;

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
  SpecimenSearchFlags search;
  std::int64_t kill_at_step = -1;
  std::optional<std::size_t> kill_run;
  std::optional<int> kill_generation;
};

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
  for (const auto& item : options.fix) cal::add_fix_spec(calibration, item);
  for (const auto& name : options.free) calibration.free.insert(name);
  calibration.bootstrap = options.bootstrap;
  calibration.seed = options.seed;

  // Everything is read and checked before anything is written: bad input leaves no output behind.
  const auto dataset = cal::load_rod_csv(options.data);
  const auto effects = cal::effects_for(dataset, options.effects, std::cout);
  for (const auto& warning : dataset.warnings) std::cerr << "bondlab calibrate: WARNING: " << warning << "\n";
  const auto result = cal::calibrate_rod_tests(dataset, calibration, effects, std::cout);
  if (!options.out.empty()) {
    // law.toml appears only together with its report and curves (common/output_set.hpp).
    OutputSet outputs(options.out);
    const auto written = cal::write_rod_calibration(outputs.staging(), dataset, result, options.plots);
    outputs.commit();
    std::string list;
    for (const auto& name : written) list += (list.empty() ? "" : ", ") + name;
    std::cout << "wrote " << options.out << "/{" << list << "}\n";
  }
  return result.result.joint.converged ? kExitOk : kExitFailure;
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
  o.fit.seed = static_cast<unsigned>(options.seed);
  options.search.apply_to(o.fit);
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
  o.search.add_to(app, group);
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
