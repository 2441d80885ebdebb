// bondlab campaign — a table of biaxial tests (axes: any configuration key and R_tb; by default the
// paper's sigma3 x R_tb) with their collected results: campaign.csv, envelopes.csv, campaign.h5,
// trends.json and figures (docs/campaign.md). Local (--jobs N), under `mpirun -n K` (a dynamic
// queue of runs over the ranks) or one run per job of a job array (--only INDEX).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_set.hpp"
#include "campaign_collect.hpp"
#include "campaign_mpi.hpp"
#include "campaign_plan.hpp"
#include "campaign_runner.hpp"
#include "command.hpp"

namespace bondlab::app {
namespace {

struct CampaignOptions {
  std::string config;
  std::string out;
  std::vector<std::string> overrides;
  int jobs = 1;
  std::optional<int> threads_per_run;
  bool resume = false;
  std::optional<std::size_t> only;
  std::string law_samples;
  std::string measured;
  bool plots = true;
  bool progress = true;
  std::int64_t kill_at_step = -1;
  std::optional<std::size_t> kill_run;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Under MPI a rank's bad input must stop every rank, not leave the others waiting at the next
// collective: true when every rank succeeded; otherwise the rank that failed throws its error and
// the others return false. Without MPI the error was thrown where it arose.
bool all_ranks_succeeded(const campaign::MpiContext* mpi, const std::string& error) {
  if (mpi == nullptr || mpi->all(error.empty())) return true;
  if (!error.empty()) throw InputError(error);
  return false;
}

int run_campaign(const CampaignOptions& o) {
  namespace cp = campaign;
  const auto started = std::chrono::steady_clock::now();
  const auto mpi = cp::MpiContext::start_if_launched();
  const int rank = mpi ? mpi->rank() : 0;
  const int ranks = mpi ? mpi->size() : 1;
  const auto plan = cp::load_plan(o.config, o.overrides, o.law_samples);
  const std::filesystem::path out(o.out);
  const auto measured = o.measured.empty() ? std::vector<cp::MeasuredCurve>{} : cp::read_measured(o.measured);
  if (o.only && *o.only >= plan.runs.size())
    throw InputError("--only " + std::to_string(*o.only) + ": the campaign has runs 0.." +
                     std::to_string(plan.runs.size() - 1));
  if (o.jobs < 1) throw InputError("--jobs must be at least 1");
  if (o.resume && !std::filesystem::is_directory(out / "runs"))
    throw InputError("--resume: " + out.string() + " holds no campaign (no runs/ directory)");
  std::filesystem::create_directories(out / "runs");
  if (rank == 0 && !o.only) {
    // Complete again only when this run has collected every file (common/output_set.hpp).
    remove_completion_marker(out);
    write_file_atomically(out / "campaign.toml", [&](std::ostream& s) { s << plan.text; });
  }

  // Samples: one per seed, prepared once (under MPI, seeds are shared out over the ranks).
  std::vector<std::size_t> seeds;
  if (o.only) {
    seeds.push_back(plan.runs[*o.only].seed_index);
  } else {
    for (std::size_t k = 0; k < plan.seeds.size(); ++k)
      if (static_cast<int>(k % static_cast<std::size_t>(ranks)) == rank) seeds.push_back(k);
  }
  std::string error;
  const auto preparation_started = std::chrono::steady_clock::now();
  try {
    cp::prepare_samples(plan, out, o.overrides, seeds);
  } catch (const std::exception& e) {
    if (!mpi) throw;
    error = e.what();
  }
  if (!all_ranks_succeeded(mpi.get(), error)) return kExitBadInput;

  const double preparation_seconds = seconds_since(preparation_started);

  // Which runs are left: finished ones (marker written last, same settings) are skipped.
  std::vector<std::size_t> todo;
  std::size_t finished_before = 0;
  if (rank == 0) {
    try {
      std::map<std::size_t, dem::Sample> samples;
      for (const auto& run : plan.runs) {
        if (o.only && run.index != *o.only) continue;
        const auto dir = cp::run_directory(out, run);
        const auto marker = cp::read_marker(dir);
        if (marker.state == cp::RunState::done) {
          if (!samples.count(run.seed_index))
            samples.emplace(run.seed_index, dem::read_sample(cp::sample_path(plan, out, run.seed_index)));
          const auto path = cp::sample_path(plan, out, run.seed_index);
          const auto resolved =
              cp::resolve_run(plan, run, samples.at(run.seed_index), path.filename().string());
          if (resolved.signature != marker.signature) {
            throw InputError({(dir / cp::kMarkerName).string(), 0, 0},
                             "this run was made with other settings (sample, configuration or law) than the "
                             "campaign's now; use another --out directory or remove the run's directory");
          }
          ++finished_before;
          continue;
        }
        todo.push_back(run.index);
      }
    } catch (const std::exception& e) {
      if (!mpi) throw;
      error = e.what();
    }
  }
  if (!all_ranks_succeeded(mpi.get(), error)) return kExitBadInput;

  const int parallel = mpi ? ranks : o.jobs;
  cp::RunnerOptions runner;
  runner.out = out;
  runner.plots = o.plots;
  runner.threads_per_run = o.threads_per_run.value_or(plan.threads_per_run.value_or(parallel > 1 ? 1 : 0));
  runner.kill_at_step = o.kill_at_step;
  runner.kill_run = o.kill_run;
  if (rank == 0) {
    std::cout << "bondlab campaign: " << plan.runs.size() << " runs";
    for (const auto& axis : plan.axes)
      std::cout << (&axis == &plan.axes.front() ? " (" : " x ") << axis.key << " " << axis.values.size();
    if (!plan.axes.empty()) std::cout << ")";
    if (plan.seeds.size() > 1) std::cout << ", " << plan.seeds.size() << " samples";
    if (!plan.law_samples.empty()) std::cout << ", " << plan.law_samples.size() << " law samples";
    std::cout << "; " << finished_before << " finished before, " << todo.size() << " to run";
    if (mpi)
      std::cout << " on " << ranks << " MPI ranks";
    else
      std::cout << " with " << o.jobs << " job" << (o.jobs > 1 ? "s" : "");
    std::cout << (runner.threads_per_run > 0
                      ? ", " + std::to_string(runner.threads_per_run) + " thread(s) per run"
                      : std::string(""))
              << std::endl;
  }
  cp::Progress progress(todo.size(), finished_before, o.progress && rank == 0);
  cp::Progress silent(0, 0, false);
  cp::Progress& mine = rank == 0 ? progress : silent;
  std::mutex tally;
  std::size_t failed_here = 0;
  double run_seconds = 0.0;  // the runs' own wall times, summed
  const auto run_here = [&](std::size_t index) {
    auto outcome = cp::run_one(plan, plan.runs.at(index), runner, mine);
    const std::lock_guard lock(tally);
    if (!outcome.ok) ++failed_here;
    run_seconds += outcome.seconds;
    return outcome;
  };
  const auto runs_started = std::chrono::steady_clock::now();
  if (mpi) {
    std::vector<std::string> names;
    for (const auto& run : plan.runs) names.push_back(run.name);
    mpi->run_queue(todo, run_here, progress, names);
  } else {
    cp::run_local(todo, o.jobs, run_here);
  }
  const double run_phase_seconds = seconds_since(runs_started);
  if (rank != 0) return kExitOk;
  if (o.only) {
    std::cout << "run " << *o.only << " (" << plan.runs[*o.only].name << "): "
              << (failed_here > 0 ? "failed"
                  : todo.empty()  ? "finished before"
                                  : "done")
              << " in " << cp::run_directory(out, plan.runs[*o.only]).string() << "\n";
    return failed_here > 0 ? kExitFailure : kExitOk;
  }
  const auto collect_started = std::chrono::steady_clock::now();
  const auto summary = cp::collect(plan, out, o.plots, measured, std::cout);
  const double collect_seconds = seconds_since(collect_started);
  const double total = seconds_since(started);
  std::printf(
      "wall time %.2f s: sample preparation %.2f s, runs %.2f s (%zu runs, their own times summed %.2f s), "
      "collected files and figures %.2f s; outside preparation and runs %.2f s (%.1f %%)\n",
      total, preparation_seconds, run_phase_seconds, todo.size(), run_seconds, collect_seconds,
      total - preparation_seconds - run_phase_seconds,
      100.0 * (total - preparation_seconds - run_phase_seconds) / std::max(total, 1e-9));
  std::cout << "wrote " << out.string() << "/{campaign.csv, envelopes.csv, campaign.h5, trends.json"
            << (plan.seeds.size() > 1 || plan.law_samples.size() > 1
                    ? ", campaign_replicates.csv, envelopes_replicates.csv"
                    : "")
            << (measured.empty() ? "" : ", measured_comparison.csv") << (o.plots ? ", figures/" : "")
            << "} and runs/<name>/\n";
  if (summary.failed > 0) {
    std::cerr << "bondlab campaign: " << summary.failed << " of " << plan.runs.size()
              << " runs failed (see above and runs/<name>/campaign_run.json); the collected files hold the "
                 "others\n";
    return kExitFailure;
  }
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    const auto name = entry.path().filename().string();
    if (name != kCompletionMarker && !name.starts_with(".")) files.push_back(name);
  }
  std::sort(files.begin(), files.end());
  write_completion_marker(out, files);
  return kExitOk;
}

Command make_campaign_command(CLI::App& parent) {
  auto o = std::make_shared<CampaignOptions>();
  auto* app = parent.add_subcommand("campaign",
                                    "A campaign of biaxial tests (default: the paper's sigma3 x R_tb) "
                                    "with envelopes, trends and figures");
  app->add_option("--config", o->config, "campaign file (TOML), e.g. data/dem/paper_campaign.toml")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--out", o->out, "output directory (rerunning into it skips finished runs, resumes others)")
      ->required();
  app->add_option("--set", o->overrides, "override a configuration value of every run: section.key=value");
  app->add_option("--jobs", o->jobs, "runs at once in this process (default 1)");
  app->add_option(
      "--threads-per-run", o->threads_per_run,
      "OpenMP threads of each run (default: 1 with --jobs > 1 or under MPI, else the OpenMP default)");
  app->add_flag("--resume", o->resume, "continue a campaign in --out (the default when it holds one)");
  app->add_option("--only", o->only,
                  "run only the run with this index (0-based; for job arrays), collect nothing");
  app->add_option("--law-samples", o->law_samples,
                  "law samples (bondlab-law-samples/1): each runs every test")
      ->check(CLI::ExistingFile);
  app->add_option(
         "--measured", o->measured,
         "laboratory curves (sigma3_Pa, axial_strain, q_Pa, volumetric_strain): overlaid, rmse per segment")
      ->check(CLI::ExistingFile);
  app->add_flag("!--no-plots", o->plots, "do not draw PNG figures");
  app->add_flag("!--no-progress", o->progress, "no progress display");
  app->add_option("--kill-at-step", o->kill_at_step, "testing aid: the process kills itself after this step")
      ->group("");
  app->add_option("--kill-run", o->kill_run, "testing aid: ... in this run only")->group("");
  return {app, [o] { return run_campaign(*o); }};
}

const bool registered = register_command(55, make_campaign_command);
}  // namespace
}  // namespace bondlab::app
