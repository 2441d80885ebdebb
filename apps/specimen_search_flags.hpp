#pragma once
// The options `calibrate --triaxial` and `diagnose --triaxial` share: how the search's DEM
// campaigns run (population, jobs, threads per run, progress), declared and carried into the fit's
// settings in one place.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#ifdef BONDLAB_HAVE_SPECIMEN
#include "bondlab/specimen/fit.hpp"
#endif

namespace bondlab::app {

struct SpecimenSearchFlags {
  std::optional<int> population;
  int jobs = 1;
  std::optional<int> threads_per_run;
  bool progress = true;

  void add_to(CLI::App* app, const std::string& group) {
    app->add_option("--population", population, "candidates per generation (default max(5, 4 + 3 ln d))")
        ->check(CLI::Range(5, 1000))
        ->group(group);
    app->add_option("--jobs", jobs, "DEM runs at once (default 1)")->check(CLI::Range(1, 4096))->group(group);
    app->add_option("--threads-per-run", threads_per_run, "OpenMP threads of each run")->group(group);
    app->add_flag("!--no-progress", progress, "no progress display")->group(group);
  }

#ifdef BONDLAB_HAVE_SPECIMEN
  // Into a fit's settings; the campaigns of a search draw no plots (the fit draws its own).
  void apply_to(specimen::FitOptions& fit) const {
    fit.population = population;
    fit.runs.jobs = jobs;
    fit.runs.threads_per_run = threads_per_run;
    fit.runs.progress = progress;
    fit.runs.plots = false;
  }
#endif
};

}  // namespace bondlab::app
