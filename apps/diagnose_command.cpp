// bondlab diagnose — how far and where the base law misses measured rod curves, and which effect
// is missing (docs/effects.md).

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/diagnosis/diagnose.hpp"
#include "bondlab/diagnosis/diagnosis_html.hpp"
#include "bondlab/diagnosis/diagnosis_json.hpp"
#include "bondlab/diagnosis/diagnosis_report.hpp"
#include "command.hpp"
#include "rod_output.hpp"
#include "specimen_search_flags.hpp"
#ifdef BONDLAB_HAVE_SPECIMEN
#include "bondlab/specimen/diagnosis.hpp"
#endif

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
  // --triaxial: the specimen-level diagnosis (docs/specimen.md, "Diagnosis")
  std::string triaxial, campaign;
  std::vector<std::string> free, candidate_ranges;
  int generations = 4, candidate_generations = 3;
  unsigned seed = 1;
  SpecimenSearchFlags search;
  bool max_effects_given = false;
};

int run_triaxial_diagnosis(const DiagnoseCommandOptions& options) {
#ifdef BONDLAB_HAVE_SPECIMEN
  if (!options.data.empty())
    throw InputError("diagnose: give either rod curves (DATA) or --triaxial MEASURED.csv, not both");
  if (options.campaign.empty())
    throw InputError("--triaxial needs --campaign C.toml (samples, law, run settings)");
  if (options.out.empty()) throw InputError("--triaxial needs --out DIR (its fits are kept there)");
  if (options.free.empty())
    throw InputError("--triaxial needs the base fit's --free KEY=LO:HI (e.g. rtb=0.5kN:3kN)");
  if (!options.json.empty())
    throw InputError("--json is an option of the rod diagnosis; with --triaxial, DIR/report.json holds it");
  specimen::SpecimenDiagnosisOptions o;
  o.measured = options.triaxial;
  o.campaign = options.campaign;
  o.out = options.out;
  o.html = options.html;
  o.free = options.free;
  o.effects = options.effects == "all" ? std::vector<std::string>{}
                                       : cl::parse_effect_list(options.effects, "--effects");
  o.candidate_ranges = options.candidate_ranges;
  o.fit.generations = options.generations;
  o.fit.seed = options.seed;
  options.search.apply_to(o.fit);
  o.candidate_generations = options.candidate_generations;
  if (options.max_effects_given) o.max_effects = options.max_effects;
  (void)specimen::diagnose_specimens(o, std::cout);
  return kExitOk;
#else
  (void)options;
  throw InputError("--triaxial: this bondlab was built without the DEM (the specimen library)");
#endif
}

void add_triaxial_options(CLI::App* app, DiagnoseCommandOptions& o) {
  const std::string group = "specimen-level diagnosis (--triaxial)";
  app->add_option(
         "--triaxial", o.triaxial,
         "measured triaxial curves (CSV: sigma3_kPa, axial_strain, q_kPa, volumetric_strain): where the "
         "DEM misses them and which effect is missing (docs/specimen.md)")
      ->check(CLI::ExistingFile)
      ->group(group);
  app->add_option("--campaign", o.campaign,
                  "campaign file: the samples with their replicate seeds, the law, the run settings")
      ->check(CLI::ExistingFile)
      ->group(group);
  app->add_option("--free", o.free,
                  "a base parameter refitted with every candidate, KEY=LO:HI (rtb, contact.mu, ...)")
      ->group(group);
  app->add_option("--candidate-range", o.candidate_ranges,
                  "a candidate parameter's range, effects.NAME.PARAM=LO:HI (default: its zero to 4x its "
                  "typical value)")
      ->group(group);
  app->add_option("--generations", o.generations, "CMA-ES generations of the base fit after generation 0")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str()
      ->group(group);
  app->add_option("--candidate-generations", o.candidate_generations,
                  "CMA-ES generations of each candidate's fit")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str()
      ->group(group);
  app->add_option("--seed", o.seed, "seed of the searches")->capture_default_str()->group(group);
  o.search.add_to(app, group);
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
  dg::write_text_report(std::cout, data, d);
  if (!options.json.empty()) write_json_file(options.json, dg::to_json(d));
  if (!options.html.empty()) html::write_page(options.html, dg::diagnosis_html(data, d));
  if (!options.out.empty()) {
    // diagnosis.json, the CSVs and plots appear together or not at all (common/output_set.hpp).
    OutputSet outputs(options.out);
    write_json_file(outputs.staging() / "diagnosis.json", dg::to_json(d));
    dg::write_report_files(outputs.staging(), d, options.plots);
    outputs.commit();
  }
  return kExitOk;
}

Command make_diagnose_command(CLI::App& parent) {
  auto options = std::make_shared<DiagnoseCommandOptions>();
  auto* app = parent.add_subcommand(
      "diagnose",
      "Compare the base law with measured rod curves: how far, where, and which effect is missing");
  app->add_option("DATA", options->data,
                  "rod CSV file (see DESIGN.md: test_id,test_type,normal_force_N,...); or --triaxial");
  app->add_option("--effects", options->effects,
                  "candidate effects: all, or a comma-separated list (bondlab effects)")
      ->capture_default_str();
  app->add_option("--json", options->json, "write the diagnosis as JSON to this file");
  app->add_option("--html", options->html,
                  "write the diagnosis as one self-contained HTML page (curves, flagged segments, ranking; "
                  "with --triaxial too)");
  app->add_option("--out", options->out,
                  "directory for plots and CSV (curves, residuals, ranking, before/after)");
  auto* max_effects =
      app->add_option("--max-effects", options->max_effects, "most effects the forward selection may add")
          ->check(CLI::Range(0, 10))
          ->capture_default_str();
  app->add_flag("!--no-plots", options->plots, "do not draw PNG plots");
  add_triaxial_options(app, *options);
  return {app, [options, max_effects] {
            options->max_effects_given = max_effects->count() > 0;
            if (!options->triaxial.empty()) return run_triaxial_diagnosis(*options);
            if (options->data.empty())
              throw InputError("diagnose: give the rod curves (DATA) or --triaxial MEASURED.csv");
            if (!options->campaign.empty() || !options->free.empty())
              throw InputError("--campaign and --free are options of --triaxial");
            return run_diagnose(*options);
          }};
}

const bool registered = register_command(30, make_diagnose_command);
}  // namespace

}  // namespace bondlab::app
