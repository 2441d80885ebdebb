// bondlab synth — the synthetic rod datasets of data/rod/ (see calibration/synthetic.hpp).
#include <iostream>
#include <memory>

#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/common/input_error.hpp"
#include "command.hpp"
#ifdef BONDLAB_HAVE_SPECIMEN
#include "bondlab/specimen/synthetic.hpp"
#endif

namespace bondlab::app {
namespace {

namespace cal = bondlab::calibration;

struct SynthOptions {
  std::string kind = "base";
  std::string out;
  cal::SyntheticOptions synthetic;
  std::vector<std::string> effects;
  // --kind triaxial (docs/specimen.md)
  std::string campaign;
  std::vector<std::string> sigma3, set;
  std::size_t points = 60;
  std::optional<double> noise_q;
  double noise_volumetric = 0.0;
  int jobs = 1;
};

void add_triaxial_options(CLI::App& app, SynthOptions& o) {
  const std::string group = "--kind triaxial";
  app.add_option("--campaign", o.campaign, "campaign file: the specimen's preparation and run settings")
      ->check(CLI::ExistingFile)
      ->group(group);
  app.add_option("--sigma3", o.sigma3,
                 "confining stresses, e.g. 50kPa 100kPa (default: the campaign's sigma3 axis)")
      ->group(group);
  app.add_option("--set", o.set,
                 "a hidden parameter value, KEY=VALUE (rtb=1.5kN, contact.mu=0.45, ...); repeatable")
      ->group(group);
  app.add_option("--points", o.points, "points per curve")->check(CLI::Range(3, 100000))->group(group);
  add_quantity(&app, "--noise-q", o.noise_q, units::Dimension::pressure,
               "measurement noise of q (sd), e.g. 1kPa")
      ->group(group);
  app.add_option("--noise-volumetric", o.noise_volumetric, "measurement noise of the volumetric strain (sd)")
      ->check(finite_range(0.0, 0.1))
      ->group(group);
  app.add_option("--jobs", o.jobs, "DEM runs at once")->check(CLI::Range(1, 4096))->group(group);
}

int write_triaxial(const SynthOptions& options,
                   const std::map<std::string, std::map<std::string, double>>& effects) {
#ifdef BONDLAB_HAVE_SPECIMEN
  if (options.campaign.empty()) throw InputError("--kind triaxial needs --campaign C.toml");
  specimen::SyntheticTriaxialOptions o;
  o.campaign = options.campaign;
  o.out = options.out;
  for (const auto& text : options.sigma3)
    o.sigma3.push_back(units::parse_quantity(text, units::Dimension::pressure));
  o.set = options.set;
  o.effects = effects;
  o.seed = options.synthetic.seed;
  o.points = options.points;
  o.noise_q = options.noise_q.value_or(0.0);
  o.noise_volumetric = options.noise_volumetric;
  o.runs.jobs = options.jobs;
  o.runs.plots = false;
  specimen::synthesise_triaxial(o, std::cout);
  return kExitOk;
#else
  (void)options;
  (void)effects;
  throw InputError("--kind triaxial: this bondlab was built without the DEM (the specimen library)");
#endif
}

std::string kind_help() {
  std::string kinds;
  for (const auto k : cal::kLabLikeKinds) kinds += (kinds.empty() ? "" : ", ") + std::string(k);
  return "base (made by the base law), paper-like, triaxial (measured-like DEM curves of a hidden specimen, "
         "docs/specimen.md), or a lab-like preset (docs/calibration.md): " +
         kinds + "; explicit options below override the preset's";
}

void add_dataset_options(CLI::App& app, cal::SyntheticOptions& s) {
  app.add_option("--seed", s.seed, "random seed")->capture_default_str();
  app.add_option("--samples", s.samples_per_test, "increments per test")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  app.add_option("--replicates", s.replicates, "specimens per test condition")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--noise-abs", s.noise_absolute, "absolute force noise sigma [N]")
      ->check(finite_range(0.0, 1e9))
      ->capture_default_str();
  app.add_option("--noise-rel", s.noise_relative, "force noise sigma relative to the test's largest force")
      ->check(finite_range(0.0, 10.0))
      ->capture_default_str();
  app.add_option("--stiffness-scatter", s.stiffness_scatter, "relative replicate scatter of k_t, k_c, k_s")
      ->check(finite_range(0.0, 0.9))
      ->capture_default_str();
  app.add_option("--strength-scatter", s.strength_scatter, "relative replicate scatter of R_tb, R_cb, R_s0")
      ->check(finite_range(0.0, 0.9))
      ->capture_default_str();
  app.add_flag("--noise-free", s.noise_free, "no noise and no scatter");
  app.add_option("--shear-normal-forces", s.shear_normal_forces,
                 "normal forces of the shear tests in N, e.g. -1000 0 2000 (default: 0 2 4 6 8 kN)")
      ->check(finite_range(-1e8, 1e8));
}

// A lab-like preset, with every option given on the command line taken over.
cal::SyntheticOptions preset_with_overrides(const SynthOptions& options, const CLI::App& app) {
  const auto& given = options.synthetic;
  auto preset = cal::lab_like_options(options.kind, given.seed);
  const auto take = [&](const char* flag, auto member) {
    if (app.count(flag) > 0) preset.*member = given.*member;
  };
  take("--samples", &cal::SyntheticOptions::samples_per_test);
  take("--replicates", &cal::SyntheticOptions::replicates);
  take("--noise-abs", &cal::SyntheticOptions::noise_absolute);
  take("--noise-rel", &cal::SyntheticOptions::noise_relative);
  take("--stiffness-scatter", &cal::SyntheticOptions::stiffness_scatter);
  take("--strength-scatter", &cal::SyntheticOptions::strength_scatter);
  take("--noise-free", &cal::SyntheticOptions::noise_free);
  take("--shear-normal-forces", &cal::SyntheticOptions::shear_normal_forces);
  if (!given.effects.empty()) preset.effects = given.effects;
  return preset;
}

int write_dataset(const std::string& out, const cal::Dataset& data) {
  cal::write_dataset_csv(out, data);
  // Tests and rows as in the file: a shear_torsion test's moment view shares its rows.
  std::size_t tests = 0, rows = 0;
  for (const auto& test : data.tests) {
    if (test.is_moment() && test.type() == contactlaw::TestType::shear_torsion) continue;
    ++tests;
    rows += test.size();
  }
  std::cout << "wrote " << out << ": " << tests << " tests, " << rows << " samples\n";
  return kExitOk;
}

Command make_synth_command(CLI::App& parent) {
  auto options = std::make_shared<SynthOptions>();
  auto* app =
      parent.add_subcommand("synth", "Write a synthetic rod dataset (paper suite, seeded noise and scatter)");
  std::vector<std::string> kinds{"base", "paper-like", "triaxial"};
  kinds.insert(kinds.end(), std::begin(cal::kLabLikeKinds), std::end(cal::kLabLikeKinds));
  app->add_option("--kind", options->kind, kind_help())->check(CLI::IsMember(kinds))->capture_default_str();
  app->add_option("--out", options->out, "CSV file to write")->required();
  add_dataset_options(*app, options->synthetic);
  add_triaxial_options(*app, *options);
  app->add_option(
      "--effect", options->effects,
      "make the base dataset with an effect: NAME (typical values) or NAME.PARAM=VALUE, repeatable");
  return {app, [options, app] {
            std::map<std::string, std::map<std::string, double>> table;
            add_effect_settings(table, options->effects);
            if (options->kind == "triaxial") return write_triaxial(*options, table);
            auto& given = options->synthetic;
            given.effects = contactlaw::effects_from(table, "--effect");
            if (options->kind == "base") return write_dataset(options->out, cal::make_base_dataset(given));
            if (options->kind == "paper-like")
              return write_dataset(options->out, cal::make_paper_like_dataset(given));
            return write_dataset(options->out, cal::make_base_dataset(preset_with_overrides(*options, *app)));
          }};
}

const bool registered = register_command(90, make_synth_command);
}  // namespace
}  // namespace bondlab::app
