// bondlab rodtest — virtual bonded-rod tests (paper Section 2) on any law.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/rod_csv.hpp"
#include "bondlab/contactlaw/rod_test.hpp"
#include "bondlab/dem/rod_engine.hpp"
#include "command.hpp"
#include "rod_output.hpp"
#include "rodtest_path.hpp"

namespace bondlab::app {
namespace {

namespace cl = bondlab::contactlaw;

struct RodtestOptions {
  std::string law = "paper-rod";
  std::optional<double> R_tb;
  std::string suite;
  std::string test;
  std::optional<double> normal_force;
  std::optional<double> max_displacement;
  std::optional<double> increment;
  std::vector<std::string> effects;  // NAME or NAME.PARAM=VALUE
  std::string engine = "rod";        // rod: the single-contact driver; dem: two discs in the DEM engine
  int samples = 500;
  std::string out;
  bool plots = true;
  std::string path;   // a loading path (bondlab-path/1) instead of the classic tests
  int specimens = 0;  // --specimens N: specimens 1..N (0: the nominal one)
};

int run_rodtest(const RodtestOptions& options) {
  if (!options.out.empty()) check_output_directory(options.out, "--out");  // before any work
  // One writer per directory (common/output_lock.hpp); a directory it had to create goes again with
  // the lock when nothing was written into it.
  std::optional<OutputLock> lock;
  if (!options.out.empty()) lock.emplace(options.out);
  auto law_file = cl::resolve_law(options.law, options.R_tb);
  add_effect_settings(law_file.effects, options.effects);
  const cl::AnyLaw law = cl::make_law(law_file, options.law);
  const auto& parameters = cl::parameters_of(law);
  if (!options.path.empty()) {
    return run_rodtest_path(
        {options.path, options.specimens, options.engine == "dem", options.out, options.plots}, law_file,
        law);
  }
  if (options.specimens != 0) throw InputError("--specimens needs --path");

  std::vector<cl::RodTestSpec> specs;
  if (!options.test.empty()) {
    const auto type = cl::parse_test_type(options.test);
    if (!type) throw InputError("--test: expected tension, compression or shear, got '" + options.test + "'");
    specs.push_back(cl::single_test_spec(
        parameters, {*type, options.normal_force, options.max_displacement, options.increment},
        options.samples));
  } else {
    if (options.normal_force || options.max_displacement || options.increment) {
      throw InputError("--normal-force, --max-displacement and --increment need --test");
    }
    specs = cl::paper_suite(parameters, options.samples);
  }

  std::vector<cl::RodTestRun> rod_runs;
  rod_runs.reserve(specs.size());
  std::visit(
      [&](const auto& typed) {
        for (const auto& spec : specs) rod_runs.push_back(cl::run_rod_test(typed, spec));
      },
      law);
  const bool dem = options.engine == "dem";
  const auto runs = dem ? dem::run_rod_tests_in_dem(law, specs) : rod_runs;

  print_rod_summary_table(std::cout, law_file, runs);
  if (dem) {
    // The DEM's contact code must give the single-contact driver's forces: a check of the engine
    // and of the law (a user's effect) in it, not a second opinion.
    constexpr double kAgreement = 1e-9;
    const auto agreement = dem::compare_drivers(runs, rod_runs);
    std::cout << "\n" << dem::describe(agreement, kAgreement) << "\n";
    if (!agreement.consistent || !(agreement.worst_relative <= kAgreement)) {
      std::cout.flush();
      std::cerr << "bondlab rodtest: the DEM engine disagrees with the rod driver"
                << (agreement.consistent ? "" : " (" + agreement.inconsistency + ")") << "\n";
      return kExitFailure;
    }
  }
  if (!options.out.empty()) {
    // The curves, summary and law appear together or not at all (common/output_set.hpp).
    OutputSet outputs(options.out);
    write_rod_outputs(outputs.staging(), law_file, runs, options.plots);
    outputs.commit();
    std::cout << "wrote " << options.out << "/{rod_tests.csv, summary.json, envelope.csv, law.toml"
              << (options.plots ? ", rod_tests.png, envelope.png" : "") << "}\n";
  }
  return kExitOk;
}

}  // namespace

namespace {
Command make_rodtest_command(CLI::App& parent) {
  auto options = std::make_shared<RodtestOptions>();
  auto* app = parent.add_subcommand(
      "rodtest", "Virtual bonded-rod tests: tension, compression, shear under a held normal force");
  app->add_option("--law", options->law, "paper-rod, paper-dem or a law file (TOML)")->capture_default_str();
  add_quantity(app, "--rtb", options->R_tb, units::Dimension::force,
               "tensile strength R_tb, e.g. 1kN (required by paper-dem; overrides R_tb otherwise)");
  auto* suite = app->add_option("--suite", options->suite,
                                "run a suite of tests: 'paper' (tension, compression, "
                                "shear at F_n = 0, 2, 4, 6, 8 kN)")
                    ->check(CLI::IsMember({"paper"}));
  auto* test = app->add_option("--test", options->test, "run one test: tension, compression or shear")
                   ->check(CLI::IsMember({"tension", "compression", "shear"}));
  suite->excludes(test);
  auto* path =
      app->add_option("--path", options->path,
                      "run a loading path (bondlab-path/1: segments of displacement or force per degree "
                      "of freedom normal, shear, rotation; data/rod/paths/)")
          ->check(CLI::ExistingFile);
  path->excludes(suite)->excludes(test);
  app->add_option(
         "--specimens", options->specimens,
         "with --path: run N specimens, each bond its own identity (a law with strength_scatter draws "
         "each one's strength)")
      ->check(CLI::Range(1, 100000));
  add_quantity(app, "--normal-force", options->normal_force, units::Dimension::force,
               "normal force held during a shear test, compression positive (e.g. 4kN, -1kN)");
  add_quantity(app, "--max-displacement", options->max_displacement, units::Dimension::length,
               "maximum displacement of a single test (e.g. 0.3mm)");
  add_quantity(app, "--increment", options->increment, units::Dimension::length,
               "displacement increment (default: max displacement / samples)");
  app->add_option("--effect,--effects", options->effects,
                  "extend the law by effects: NAME (typical values) or NAME.PARAM=VALUE in SI; repeatable or "
                  "comma-separated; see 'bondlab effects'")
      ->delimiter(',');
  app->add_option("--engine", options->engine,
                  "rod: the single-contact driver; dem: two bonded discs in the DEM engine, driven along the "
                  "same path (checked against the rod driver to 1e-9 of each test's force scale)")
      ->check(CLI::IsMember({"rod", "dem"}))
      ->capture_default_str();
  app->add_option("--samples", options->samples, "increments per test")
      ->check(CLI::Range(10, 10000000))
      ->capture_default_str();
  app->add_option("--out", options->out,
                  "output directory (rod_tests.csv, summary.json, envelope.csv, PNG plots)");
  app->add_flag("!--no-plots", options->plots, "do not draw PNG plots");
  return {app, [options] {
            if (options->suite.empty() && options->test.empty() && options->path.empty())
              options->suite = "paper";
            return run_rodtest(*options);
          }};
}

const bool registered = register_command(10, make_rodtest_command);
}  // namespace

}  // namespace bondlab::app
