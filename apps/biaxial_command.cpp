// bondlab biaxial — drained biaxial compression of a prepared sample (paper Section 3.3).
#include <csignal>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "biaxial_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_output.hpp"
#include "bondlab/dem/convergence_run.hpp"
#include "bondlab/dem/law_choice.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/validate.hpp"
#include "command.hpp"
#include "progress_bar.hpp"

namespace bondlab::app {
namespace {

struct BiaxialOptions {
  std::string sample;
  dem::LawChoice law;
  std::optional<double> sigma3;
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  bool resume = false;
  bool plots = true;
  bool progress = true;
  std::int64_t kill_at_step = -1;
  int kill_signal = SIGKILL;
  std::vector<std::string> check_convergence;  // halvings: rate, damping, time_step
};

int run_biaxial_command(const BiaxialOptions& o) {
  const auto halvings = dem::parse_halvings(o.check_convergence, "--check-convergence");
  const auto sample = dem::read_sample(o.sample);
  auto config = dem::load_config(dem::test_config(sample.config), o.config, o.overrides);
  if (o.sigma3) config.sigma3 = *o.sigma3;
  dem::validate_stresses(config);
  const auto [law, origin] = dem::choose_law(o.law, config);
  const std::filesystem::path dir(o.out);
  create_output_directory(dir, "--out");
  // One writer per directory (common/output_lock.hpp): a second biaxial into DIR is refused.
  const OutputLock lock(dir);
  // results, series, summary and plots are committed together, after the run (common/output_set.hpp).
  OutputSet outputs(dir);

  dem::BiaxialRun run;
  run.config = config;
  run.law = law;
  run.law_origin = origin;
  run.sample_name = std::filesystem::path(o.sample).filename().string();
  run.checkpoint = dir / "checkpoint.h5";
  run.resume = o.resume;
  run.kill_at_step = o.kill_at_step;
  run.kill_signal = o.kill_signal;
  auto bar = std::make_shared<ProgressBar>(o.progress);
  run.progress = [bar](const dem::BiaxialProgress& p) { bar->update(p); };
  if (o.resume && !std::filesystem::exists(run.checkpoint)) {
    std::cerr << "bondlab biaxial: no checkpoint in " << dir.string() << "; starting from the sample\n";
  }
  std::cout << "bondlab biaxial: " << sample.state.particles.size() << " discs, sigma3 "
            << config.sigma3 / 1e3 << " kPa, law: " << origin << "\n";
  const auto result = dem::run_biaxial(sample, run);
  dem::check_series_is_physical(result.series);

  // The test's own checkpoint stays until every halving is done: a killed check keeps the test.
  dem::ConvergenceRunOptions check{dir, outputs.staging(), o.resume, {}, {}};
  check.make_progress = [&o] {
    auto again = std::make_shared<ProgressBar>(o.progress);
    return [again](const dem::BiaxialProgress& p) { again->update(p); };
  };
  check.announce = [](const std::vector<std::string>& settings) {
    std::cout << "convergence check: the test again with";
    for (const auto& s : settings) std::cout << (&s == &settings.front() ? " " : ", ") << s;
    std::cout << "\n" << std::flush;
  };
  const auto changes = dem::run_convergence_check(sample, run, result, halvings, check);

  // Every file into the staging directory, committed together; the checkpoints go only after.
  const auto figures = dem::write_biaxial_outputs(
      outputs.staging(), result, config, run.sample_name, origin, law, sample.state.particles.size(), o.plots,
      {}, changes.empty() ? nlohmann::json::object() : dem::convergence_json(changes));
  outputs.commit();
  std::error_code ignored;
  std::filesystem::remove(run.checkpoint, ignored);  // the test is complete; results hold everything
  for (const auto h : halvings) std::filesystem::remove(dem::halved_checkpoint(dir, h), ignored);
  print_biaxial_report(figures, result, changes, halvings, dir, o.plots);
  return kExitOk;
}

Command make_biaxial_command(CLI::App& parent) {
  auto o = std::make_shared<BiaxialOptions>();
  auto* app = parent.add_subcommand("biaxial", "Drained biaxial compression of a prepared DEM sample");
  app->add_option("--sample", o->sample, "sample file from `bondlab prepare`")->required();
  add_quantity(app, "--sigma3", o->sigma3, units::Dimension::pressure, "confining stress, e.g. 100kPa");
  add_quantity(app, "--rtb", o->law.R_tb, units::Dimension::force,
               "bond tensile strength R_tb, e.g. 1kN (0kN: unbonded)");
  auto* law = app->add_option("--law", o->law.law_file,
                              "law file used as written (from `bondlab calibrate` or by hand)")
                  ->check(CLI::ExistingFile);
  auto* envelope = app->add_option("--envelope-from", o->law.envelope_from,
                                   "rod law file: take only R_s0/R_tb, m, n; DEM stiffnesses, mu and --rtb")
                       ->check(CLI::ExistingFile);
  law->excludes(envelope);
  app->add_option("--config", o->config,
                  "TOML applied over the sample's configuration ([biaxial], [dem], ...)")
      ->check(CLI::ExistingFile);
  app->add_option("--set", o->overrides, "override a configuration value: section.key=value (repeatable)");
  app->add_option("--out", o->out, "output directory")->required();
  app->add_flag("--resume", o->resume, "continue from the checkpoint in the output directory");
  app->add_option("--check-convergence", o->check_convergence,
                  "run the test again with each named setting halved (rate, damping, time_step; comma-"
                  "separated) and record the changes of peak q, residual q and dilation in summary.json")
      ->delimiter(',');
  app->add_flag("!--no-plots", o->plots, "do not draw PNG plots");
  app->add_flag("!--no-progress", o->progress, "no progress bar");
  app->add_option("--kill-at-step", o->kill_at_step, "testing aid: the process kills itself after this step")
      ->group("");
  app->add_option("--kill-signal", o->kill_signal, "testing aid: ... with this signal (default 9, SIGKILL)")
      ->group("");
  return {app, [o] { return run_biaxial_command(*o); }};
}

const bool registered = register_command(50, make_biaxial_command);
}  // namespace
}  // namespace bondlab::app
