#include "bondlab/campaign/campaign.hpp"

#include <fmt/printf.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>

#include "bondlab/campaign/collect.hpp"
#include "bondlab/campaign/mpi_queue.hpp"
#include "bondlab/campaign/plan.hpp"
#include "bondlab/campaign/runner.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_set.hpp"

namespace bondlab::campaign {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Under MPI a rank's bad input must stop every rank, not leave the others waiting at the next
// collective: true when every rank succeeded; otherwise the rank that failed throws its error and
// the others return false. Without MPI the error was thrown where it arose.
bool all_ranks_succeeded(const MpiContext* mpi, const std::string& error) {
  if (mpi == nullptr || mpi->all(error.empty())) return true;
  if (!error.empty()) throw InputError(error);
  return false;
}

// Runs `step` on this rank; under MPI its error is held until every rank has reported, so that
// all ranks stop together (false: another rank failed).
template <class Step>
bool on_every_rank(const MpiContext* mpi, Step&& step) {
  std::string error;
  try {
    step();
  } catch (const std::exception& e) {
    if (mpi == nullptr) throw;
    error = e.what();
  }
  return all_ranks_succeeded(mpi, error);
}

void check_options(const CampaignOptions& o, const Plan& plan) {
  if (o.only && *o.only >= plan.runs.size())
    throw InputError("--only " + std::to_string(*o.only) + ": the campaign has runs 0.." +
                     std::to_string(plan.runs.size() - 1));
  if (o.jobs < 1) throw InputError("--jobs must be at least 1");
  if (o.resume && !std::filesystem::is_directory(o.out / "runs"))
    throw InputError("--resume: " + o.out.string() + " holds no campaign (no runs/ directory)");
}

// The seeds whose samples this rank prepares: the one of --only's run, or every rank-th.
std::vector<std::size_t> seeds_of_rank(const Plan& plan, const CampaignOptions& o, int rank, int ranks) {
  if (o.only) return {plan.runs[*o.only].seed_index};
  std::vector<std::size_t> seeds;
  for (std::size_t k = 0; k < plan.seeds.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(ranks)) == rank) seeds.push_back(k);
  return seeds;
}

struct RunsLeft {
  std::vector<std::size_t> todo;
  std::size_t finished_before = 0;
};

// Which runs are left: finished ones (marker written last, same settings) are skipped; a finished
// run made with other settings is an error.
RunsLeft runs_left(const Plan& plan, const CampaignOptions& o) {
  RunsLeft left;
  std::map<std::size_t, dem::Sample> samples;
  for (const auto& run : plan.runs) {
    if (o.only && run.index != *o.only) continue;
    const auto dir = run_directory(o.out, run);
    const auto marker = read_marker(dir);
    if (marker.state != RunState::done) {
      left.todo.push_back(run.index);
      continue;
    }
    const auto path = sample_path(plan, o.out, run.seed_index);
    if (!samples.count(run.seed_index)) samples.emplace(run.seed_index, dem::read_sample(path));
    const auto resolved = resolve_run(plan, run, samples.at(run.seed_index), path.filename().string());
    if (resolved.signature != marker.signature) {
      throw InputError({(dir / kMarkerName).string(), 0, 0},
                       "this run was made with other settings (sample, configuration or law) than the "
                       "campaign's now; use another --out directory or remove the run's directory");
    }
    ++left.finished_before;
  }
  return left;
}

void print_header(std::ostream& report, const Plan& plan, const CampaignOptions& o, const RunsLeft& left,
                  const RunnerOptions& runner, const MpiContext* mpi) {
  report << "bondlab campaign: " << plan.runs.size() << " runs";
  for (const auto& axis : plan.axes)
    report << (&axis == &plan.axes.front() ? " (" : " x ") << axis.key << " " << axis.values.size();
  if (!plan.axes.empty()) report << ")";
  if (plan.seeds.size() > 1) report << ", " << plan.seeds.size() << " samples";
  if (!plan.law_samples.empty()) report << ", " << plan.law_samples.size() << " law samples";
  report << "; " << left.finished_before << " finished before, " << left.todo.size() << " to run";
  if (mpi)
    report << " on " << mpi->size() << " MPI ranks";
  else
    report << " with " << o.jobs << " job" << (o.jobs > 1 ? "s" : "");
  if (runner.threads_per_run > 0) report << ", " << runner.threads_per_run << " thread(s) per run";
  report << std::endl;
}

struct RunTally {
  std::size_t failed = 0;
  double run_seconds = 0.0;    // the runs' own wall times, summed
  double phase_seconds = 0.0;  // wall time of the whole run phase
};

// Runs `todo` in this process (jobs threads) or over the MPI ranks' queue.
RunTally execute_runs(const Plan& plan, const std::vector<std::size_t>& todo, std::size_t finished_before,
                      const CampaignOptions& o, const RunnerOptions& runner, const MpiContext* mpi) {
  const bool root = mpi == nullptr || mpi->rank() == 0;
  Progress progress(todo.size(), finished_before, o.progress && root);
  Progress silent(0, 0, false);
  Progress& mine = root ? progress : silent;
  std::mutex tally_mutex;
  RunTally tally;
  const auto run_here = [&](std::size_t index) {
    auto outcome = run_one(plan, plan.runs.at(index), runner, mine);
    const std::lock_guard lock(tally_mutex);
    if (!outcome.ok) ++tally.failed;
    tally.run_seconds += outcome.seconds;
    return outcome;
  };
  const auto started = Clock::now();
  if (mpi) {
    std::vector<std::string> names;
    for (const auto& run : plan.runs) names.push_back(run.name);
    mpi->run_queue(todo, run_here, progress, names);
  } else {
    run_local(todo, o.jobs, run_here);
  }
  tally.phase_seconds = seconds_since(started);
  return tally;
}

struct Timings {
  double preparation = 0.0, collect = 0.0, total = 0.0;
};

void print_footer(std::ostream& report, const Plan& plan, const CampaignOptions& o, bool measured,
                  std::size_t ran, const RunTally& tally, const Timings& t) {
  const double outside = t.total - t.preparation - tally.phase_seconds;
  report << fmt::sprintf(
      "wall time %.2f s: sample preparation %.2f s, runs %.2f s (%zu runs, their own times summed %.2f s), "
      "collected files and figures %.2f s; outside preparation and runs %.2f s (%.1f %%)\n",
      t.total, t.preparation, tally.phase_seconds, ran, tally.run_seconds, t.collect, outside,
      100.0 * outside / std::max(t.total, 1e-9));
  report << "wrote " << o.out.string() << "/{campaign.csv, envelopes.csv, campaign.h5, trends.json"
         << (plan.seeds.size() > 1 || plan.law_samples.size() > 1
                 ? ", campaign_replicates.csv, envelopes_replicates.csv"
                 : "")
         << (measured ? ", measured_comparison.csv" : "") << (o.plots ? ", figures/" : "")
         << "} and runs/<name>/\n";
}

// The completion marker lists every file of the collected campaign (common/output_set.hpp).
void mark_complete(const std::filesystem::path& out) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    const auto name = entry.path().filename().string();
    if (name != kCompletionMarker && !name.starts_with(".")) files.push_back(name);
  }
  std::sort(files.begin(), files.end());
  write_completion_marker(out, files);
}

RunnerOptions runner_options(const Plan& plan, const CampaignOptions& o, const MpiContext* mpi) {
  const int parallel = mpi ? mpi->size() : o.jobs;
  RunnerOptions runner;
  runner.out = o.out;
  runner.plots = o.plots;
  runner.threads_per_run = o.threads_per_run.value_or(plan.threads_per_run.value_or(parallel > 1 ? 1 : 0));
  runner.kill_at_step = o.kill_at_step;
  runner.kill_run = o.kill_run;
  return runner;
}

}  // namespace

CampaignOutcome run_campaign(const CampaignOptions& o, std::ostream& report) {
  const auto started = Clock::now();
  const auto mpi = MpiContext::start_if_launched();
  const bool root = !mpi || mpi->rank() == 0;
  const auto plan = load_plan(o.config, o.overrides, o.law_samples);
  const auto measured = o.measured.empty() ? std::vector<MeasuredCurve>{} : read_measured(o.measured);
  check_options(o, plan);
  std::filesystem::create_directories(o.out / "runs");
  if (root && !o.only) {
    // Complete again only when this run has collected every file (common/output_set.hpp).
    remove_completion_marker(o.out);
    write_file_atomically(o.out / "campaign.toml", [&](std::ostream& s) { s << plan.text; });
  }
  CampaignOutcome outcome;
  outcome.runs = plan.runs.size();
  outcome.status = CampaignStatus::stopped;
  Timings timings;
  const auto seeds = seeds_of_rank(plan, o, mpi ? mpi->rank() : 0, mpi ? mpi->size() : 1);
  const auto preparation_started = Clock::now();
  if (!on_every_rank(mpi.get(), [&] { prepare_samples(plan, o.out, o.overrides, seeds); })) return outcome;
  timings.preparation = seconds_since(preparation_started);

  RunsLeft left;
  if (!on_every_rank(mpi.get(), [&] {
        if (root) left = runs_left(plan, o);
      }))
    return outcome;
  const auto runner = runner_options(plan, o, mpi.get());
  if (root) print_header(report, plan, o, left, runner, mpi.get());
  const auto tally = execute_runs(plan, left.todo, left.finished_before, o, runner, mpi.get());
  outcome.finished_before = left.finished_before;
  outcome.ran = left.todo.size();
  if (!root) {
    outcome.status = CampaignStatus::worker_done;
    return outcome;
  }
  if (o.only) {
    outcome.failed = tally.failed;
    outcome.status = tally.failed > 0 ? CampaignStatus::only_run_failed : CampaignStatus::only_run_done;
    report << "run " << *o.only << " (" << plan.runs[*o.only].name << "): "
           << (tally.failed > 0    ? "failed"
               : left.todo.empty() ? "finished before"
                                   : "done")
           << " in " << run_directory(o.out, plan.runs[*o.only]).string() << "\n";
    return outcome;
  }
  const auto collect_started = Clock::now();
  const auto summary = collect(plan, o.out, o.plots, measured, report);
  timings.collect = seconds_since(collect_started);
  timings.total = seconds_since(started);
  print_footer(report, plan, o, !measured.empty(), left.todo.size(), tally, timings);
  outcome.failed = summary.failed;
  if (summary.failed > 0) {
    outcome.status = CampaignStatus::runs_failed;
    return outcome;
  }
  mark_complete(o.out);
  outcome.status = CampaignStatus::complete;
  return outcome;
}

}  // namespace bondlab::campaign
