// bondlab biaxial — drained biaxial compression of a prepared sample (paper Section 3.3).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "biaxial_output.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/convergence_check.hpp"
#include "bondlab/dem/results.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/validate.hpp"
#include "command.hpp"

namespace bondlab::app {
namespace {

namespace cl = bondlab::contactlaw;

struct BiaxialOptions {
  std::string sample;
  std::optional<double> sigma3;
  std::optional<double> R_tb;
  std::string law;
  std::string envelope_from;
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  bool resume = false;
  bool plots = true;
  bool progress = true;
  std::int64_t kill_at_step = -1;
  std::vector<std::string> check_convergence;  // halvings: rate, damping, time_step
};

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

// The files of one halving of the convergence check in the output directory.
std::filesystem::path halved_checkpoint(const std::filesystem::path& dir, dem::Halving h) {
  return dir / ("checkpoint_half_" + std::string(dem::halving_name(h)) + ".h5");
}
std::string halved_series_name(dem::Halving h) {
  return "series_half_" + std::string(dem::halving_name(h)) + ".csv";
}

std::vector<dem::Halving> parse_halvings(const std::vector<std::string>& names) {
  std::vector<dem::Halving> out;
  for (const auto& name : names) {
    const auto h = dem::parse_halving(name);
    if (!h) {
      throw InputError({"--check-convergence", 0, 0},
                       "unknown halving '" + name + "' (expected rate, damping or time_step)");
    }
    if (std::find(out.begin(), out.end(), *h) == out.end()) out.push_back(*h);
  }
  return out;
}

// The test's law and a sentence saying where it came from (recorded in every output).
std::pair<cl::LawFile, std::string> choose_law(const BiaxialOptions& o, const dem::Config& config) {
  char text[512];
  if (!o.law.empty()) {
    auto law = cl::read_law_file(o.law);
    (void)cl::make_law(law, o.law);  // its [effects] must all be known (exit 2 naming the one that is not)
    std::string origin = "law file " + o.law + " (as written";
    if (o.R_tb) {
      law.parameters.R_tb = *o.R_tb;
      cl::validate(law.parameters);
      std::snprintf(text, sizeof text, "; R_tb replaced by --rtb = %g N", *o.R_tb);
      origin += text;
    }
    return {law, origin + ")"};
  }
  if (!o.R_tb)
    throw InputError("--rtb is required (0, 1kN or 2kN in the paper) unless --law gives the whole law");
  auto p = dem::dem_parameters(config, *o.R_tb);
  if (!o.envelope_from.empty()) {
    const auto rod = cl::read_law_file(o.envelope_from);
    if (!(rod.parameters.R_tb > 0.0)) {
      throw InputError({o.envelope_from, 0, 0},
                       "--envelope-from needs a bonded law (R_tb > 0) to take R_s0/R_tb from");
    }
    if (!rod.effects.empty()) {  // they would be dropped: refuse rather than run another law
      throw InputError({o.envelope_from, 0, 0},
                       "--envelope-from takes only R_s0/R_tb, m and n; the file's [effects] (" +
                           rod.effects.begin()->first + (rod.effects.size() > 1 ? ", ..." : "") +
                           ") would be lost: use --law with a DEM law file that has them");
    }
    const double ratio = rod.parameters.R_s0 / rod.parameters.R_tb;
    p = dem::with_envelope_shape(p, rod.parameters);
    std::snprintf(text, sizeof text,
                  "envelope shape from %s (R_s0/R_tb = %.6g, m = %.6g, n = %.6g) with the DEM's stiffnesses "
                  "(k_n %g N/m, k_s %g N/m), mu %g and R_tb = %g N (paper Eq. 1 -> Eq. 2)",
                  o.envelope_from.c_str(), ratio, p.m, p.n, p.k_c, p.k_s, p.mu, p.R_tb);
    return {cl::LawFile{"dem-envelope-from-rod", text, p, {}, {{"envelope_from", o.envelope_from}}}, text};
  }
  cl::validate(p);
  std::snprintf(text, sizeof text,
                "paper-dem: Table 1 stiffnesses (k_n %g N/m, k_s %g N/m), mu %g, Eq. 2 envelope, R_tb = %g N",
                p.k_c, p.k_s, p.mu, p.R_tb);
  return {cl::LawFile{"paper-dem", text, p, {}, {}}, text};
}

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), tty_(::isatty(STDERR_FILENO) != 0) {}
  void update(const dem::BiaxialProgress& p) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (p.consolidating) {
      if (tty_ && now - last_ < std::chrono::milliseconds(200)) return;
      last_ = now;
      std::fprintf(stderr,
                   tty_ ? "\rconsolidating: step %lld, worst wall stress error %.2f%%   "
                        : "consolidating: step %lld, worst wall stress error %.2f%%\n",
                   static_cast<long long>(p.steps), 100.0 * p.sigma3_error);
      return;
    }
    if (!shear_started_) {
      shear_started_ = true;
      shear_start_ = now;
      start_strain_ = p.axial_strain;
      if (tty_) std::fputc('\n', stderr);
    }
    const double fraction = std::clamp(p.axial_strain / p.target_strain, 0.0, 1.0);
    const bool final = fraction >= 1.0;
    if (tty_ ? (now - last_ < std::chrono::milliseconds(200) && !final) : (fraction < next_line_ && !final))
      return;
    last_ = now;
    next_line_ = std::floor(fraction * 10.0 + 1.0) / 10.0;
    const double elapsed = std::chrono::duration<double>(now - shear_start_).count();
    const double done = (p.axial_strain - start_strain_) / std::max(p.target_strain - start_strain_, 1e-12);
    const double eta = done > 1e-6 ? elapsed * (1.0 - done) / done : 0.0;
    char bar[31];
    const int filled = static_cast<int>(fraction * 30.0);
    for (int k = 0; k < 30; ++k) bar[k] = k < filled ? '#' : '.';
    bar[30] = '\0';
    std::fprintf(stderr, "%s[%s] eps_a %5.2f%%  q %8.2f kPa  bonds broken %6lld  ETA %4.0f s%s",
                 tty_ ? "\r" : "", bar, 100.0 * p.axial_strain, p.q / 1e3, static_cast<long long>(p.broken),
                 eta, tty_ ? (final ? "\n" : "") : "\n");
  }

 private:
  bool enabled_, tty_;
  bool shear_started_ = false;
  double start_strain_ = 0.0, next_line_ = 0.0;
  std::chrono::steady_clock::time_point last_{}, shear_start_{};
};

int run_biaxial_command(const BiaxialOptions& o) {
  const auto halvings = parse_halvings(o.check_convergence);
  const auto sample = dem::read_sample(o.sample);
  auto config = dem::load_config(dem::test_config(sample.config), o.config, o.overrides);
  if (o.sigma3) config.sigma3 = *o.sigma3;
  dem::validate_stresses(config);
  const auto [law, origin] = choose_law(o, config);
  if (const auto problem = cl::implausible_parameters(law.parameters)) {
    throw InputError({o.law.empty() ? "--rtb" : o.law, 0, 0}, *problem);
  }
  const std::filesystem::path dir(o.out);
  create_output_directory(dir, "--out");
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
  ProgressBar bar(o.progress);
  run.progress = [&bar](const dem::BiaxialProgress& p) { bar.update(p); };
  if (o.resume && !std::filesystem::exists(run.checkpoint)) {
    std::cerr << "bondlab biaxial: no checkpoint in " << dir.string() << "; starting from the sample\n";
  }
  std::cout << "bondlab biaxial: " << sample.state.particles.size() << " discs, sigma3 "
            << config.sigma3 / 1e3 << " kPa, law: " << origin << "\n";

  const auto result = dem::run_biaxial(sample, run);
  dem::check_series_is_physical(result.series);

  // The convergence check: the same test from the same sample, one setting halved at a time. Each
  // run has its own checkpoint (--resume continues it); the test's own checkpoint stays until all
  // are done, so that a killed check does not lose the test.
  std::vector<dem::ConvergenceChange> changes;
  if (!halvings.empty()) {
    const auto base = dem::summarize(result, config.max_inertial_number, config.max_unbalanced_force_ratio);
    for (const auto h : halvings) {
      auto [halved_config, settings] = dem::halved(config, h);
      dem::validate_config(halved_config);
      std::cout << "convergence check: the test again with " << joined(settings) << "\n" << std::flush;
      dem::BiaxialRun again = run;
      again.config = halved_config;
      again.checkpoint = halved_checkpoint(dir, h);
      again.resume = o.resume && std::filesystem::exists(again.checkpoint);
      again.kill_at_step = -1;
      ProgressBar again_bar(o.progress);
      again.progress = [&again_bar](const dem::BiaxialProgress& p) { again_bar.update(p); };
      const auto other = dem::run_biaxial(sample, again);
      dem::check_series_is_physical(other.series);
      write_file_atomically(outputs.staging() / halved_series_name(h),
                            [&](std::ostream& out) { out << dem::series_csv(other.series); });
      changes.push_back(dem::compare(
          base,
          dem::summarize(other, halved_config.max_inertial_number, halved_config.max_unbalanced_force_ratio),
          h, settings));
    }
  }

  // Every file into the staging directory, committed together; the checkpoints go only after.
  const auto figures = write_biaxial_outputs(
      outputs.staging(), result, config, run.sample_name, origin, law, sample.state.particles.size(), o.plots,
      {}, changes.empty() ? nlohmann::json::object() : convergence_json(changes));
  outputs.commit();
  std::error_code ignored;
  std::filesystem::remove(run.checkpoint, ignored);  // the test is complete; results hold everything
  for (const auto h : halvings) {
    std::filesystem::remove(halved_checkpoint(dir, h), ignored);
  }
  const auto& info = result.info;

  std::printf(
      "peak q = (s1-s3)/2 %.2f kPa at eps_a %.2f%%%s; residual q %.2f kPa; eps_v min %.2f%%, final %.2f%%\n",
      figures.peak_q / 1e3, 100.0 * figures.axial_strain_at_peak,
      figures.peak_is_distinct ? "" : " (no distinct peak: the curve does not soften)",
      figures.residual_q / 1e3, 100.0 * figures.min_volumetric_strain,
      100.0 * figures.final_volumetric_strain);
  std::printf(
      "bonds formed %lld, broken %lld tension + %lld shear, %lld crushed\n",
      static_cast<long long>(figures.bonds_formed), static_cast<long long>(figures.bonds_broken_tension),
      static_cast<long long>(figures.bonds_broken_shear), static_cast<long long>(figures.bonds_crushed));
  std::printf(
      "sigma3 servo error after %.1f%% strain: max %.3f%%, mean %.3f%%; inertial number nominal %.2e, "
      "measured "
      "median %.2e (max %.2e); unbalanced-force ratio median %.2e; dt %.3g s; %.1f s wall\n",
      100.0 * dem::kSettleStrain, 100.0 * figures.sigma3_error_max, 100.0 * figures.sigma3_error_mean,
      info.inertial_number, figures.inertial_number_median, figures.inertial_number_max,
      figures.unbalanced_force_ratio_median, info.time_step, result.wall_seconds);
  for (const auto& violation : figures.quasi_static_violations) {
    std::fprintf(
        stderr,
        "bondlab biaxial: WARNING: the test was not quasi-static: %s; lower biaxial.inertial_number\n",
        violation.c_str());
  }
  for (const auto& c : changes) {
    std::printf(
        "half the %s (%s): peak q %.2f kPa (%+.2f %%), residual q %.2f kPa (%+.2f %%), max dilation "
        "%.3f %% (%+.3f %% strain): %s\n",
        c.halving == dem::Halving::time_step ? "time step"
                                             : std::string(dem::halving_name(c.halving)).c_str(),
        joined(c.settings).c_str(), c.figures.peak_q / 1e3, 100.0 * c.peak_q_change,
        c.figures.residual_q / 1e3, 100.0 * c.residual_q_change, 100.0 * c.figures.max_dilation,
        100.0 * c.max_dilation_change, c.within_tolerance ? "within tolerance" : "NOT within tolerance");
    for (const auto& violation : dem::convergence_violations(c)) {
      std::fprintf(stderr, "bondlab biaxial: WARNING: not converged: %s\n", violation.c_str());
    }
  }
  std::string series_files;
  for (const auto h : halvings) series_files += ", " + halved_series_name(h);
  std::printf("wrote %s/{results.h5, results.xdmf, series.csv, summary.json%s%s}\n", dir.string().c_str(),
              series_files.c_str(),
              o.plots ? ", q_axial_strain.png, volumetric_axial_strain.png, bonds_axial_strain.png" : "");
  return kExitOk;
}

Command make_biaxial_command(CLI::App& parent) {
  auto o = std::make_shared<BiaxialOptions>();
  auto* app = parent.add_subcommand("biaxial", "Drained biaxial compression of a prepared DEM sample");
  app->add_option("--sample", o->sample, "sample file from `bondlab prepare`")->required();
  add_quantity(app, "--sigma3", o->sigma3, units::Dimension::pressure, "confining stress, e.g. 100kPa");
  add_quantity(app, "--rtb", o->R_tb, units::Dimension::force,
               "bond tensile strength R_tb, e.g. 1kN (0kN: unbonded)");
  auto* law =
      app->add_option("--law", o->law, "law file used as written (from `bondlab calibrate` or by hand)")
          ->check(CLI::ExistingFile);
  auto* envelope = app->add_option("--envelope-from", o->envelope_from,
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
  return {app, [o] { return run_biaxial_command(*o); }};
}

const bool registered = register_command(50, make_biaxial_command);
}  // namespace
}  // namespace bondlab::app
