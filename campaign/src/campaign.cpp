#include "bondlab/campaign/campaign.hpp"

#include <fmt/printf.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>

#include "bondlab/campaign/collect.hpp"
#include "bondlab/campaign/mpi_queue.hpp"
#include "bondlab/campaign/plan.hpp"
#include "bondlab/campaign/runner.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/interrupt.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"

namespace bondlab::campaign {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Under MPI a rank's bad input (or a signal) must stop every rank, not leave the others waiting at
// the next collective: `step` runs on this rank, its error is held until every rank has reported,
// then the rank that failed throws its error and the others return false (bad input elsewhere) or
// throw Interrupted (a signal elsewhere). Without MPI the error is thrown where it arose.
template <class Step>
bool on_every_rank(const MpiContext* mpi, Step&& step) {
  enum { kOk = 0, kBadInput = 1, kInterrupted = 2 };
  int mine = kOk;
  std::string error;
  std::exception_ptr stop;
  try {
    step();
  } catch (const Interrupted&) {
    if (mpi == nullptr) throw;
    mine = kInterrupted;
    stop = std::current_exception();
  } catch (const std::exception& e) {
    if (mpi == nullptr) throw;
    mine = kBadInput;
    error = e.what();
  }
  if (mpi == nullptr) return true;
  const int worst = mpi->max(mine);
  if (worst == kOk) return true;
  if (stop) std::rethrow_exception(stop);
  if (mine == kBadInput) throw InputError(error);
  if (worst == kInterrupted)
    throw Interrupted(interrupt_signal(), "on another rank, before the runs", Continuation::resume_flag);
  return false;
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
  double run_seconds = 0.0;              // the runs' own wall times, summed
  double phase_seconds = 0.0;            // wall time of the whole run phase
  std::vector<std::string> interrupted;  // "NAME where", stopped by a signal (checkpoint written)
  std::vector<std::string> lost;         // "NAME (rank R)", their MPI rank was lost
  std::vector<std::string> unanswered;   // "NAME (rank R)", no word from their rank after the signal
  bool coordinator_lost = false;         // an MPI worker that lost rank 0
};

// Runs `todo` in this process (jobs threads) or over the MPI ranks' queue.
RunTally execute_runs(const Plan& plan, const std::vector<std::size_t>& todo, std::size_t finished_before,
                      const CampaignOptions& o, const RunnerOptions& runner, const MpiContext* mpi) {
  const bool root = mpi == nullptr || mpi->rank() == 0;
  Progress progress(todo.size(), finished_before, o.progress && root, root ? o.observer : ProgressObserver());
  Progress silent(0, 0, false);
  Progress& mine = root ? progress : silent;
  std::mutex tally_mutex;
  RunTally tally;
  const auto run_here = [&](std::size_t index) {
    auto outcome = run_one(plan, plan.runs.at(index), runner, mine);
    const std::lock_guard lock(tally_mutex);
    if (outcome.interrupted)
      tally.interrupted.push_back(plan.runs.at(index).name + " " + outcome.reason);
    else if (!outcome.ok)
      ++tally.failed;
    tally.run_seconds += outcome.seconds;
    return outcome;
  };
  const auto started = Clock::now();
  if (mpi) {
    std::vector<std::string> names;
    for (const auto& run : plan.runs) names.push_back(run.name);
    auto queue = mpi->run_queue(todo, run_here, progress, names, o.rank_timeout);
    for (auto& name : queue.interrupted) tally.interrupted.push_back(std::move(name));
    tally.lost = std::move(queue.lost);
    tally.unanswered = std::move(queue.unanswered);
    tally.coordinator_lost = queue.coordinator_lost;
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
  if (!o.kill_rank || (mpi ? mpi->rank() : 0) == *o.kill_rank) {
    runner.kill_at_step = o.kill_at_step;
    runner.kill_run = o.kill_run;
    runner.kill_signal = o.kill_signal;
  }
  runner.lock_runs = !o.only;  // --only holds its run's lock itself (run_campaign)
  return runner;
}

// After a signal, or with a lost MPI rank: what stopped, on the report and in the exception that
// ends the call (nothing is collected; the next call resumes every unfinished run).
[[noreturn]] void stop_campaign(std::ostream& report, const RunTally& tally, std::size_t finished_before,
                                std::size_t to_run, const MpiContext* mpi) {
  for (const auto& run : tally.interrupted) report << "campaign: interrupted: " << run << "\n";
  for (const auto& run : tally.lost)
    report << "campaign: lost with its MPI rank: " << run << " (its last checkpoint stays)\n";
  for (const auto& run : tally.unanswered)
    report << "campaign: no word after the signal from " << run
           << " (stopped with a checkpoint, or lost: its last checkpoint stays)\n";
  std::vector<std::string> parts;
  const auto count = [](std::size_t n) { return std::to_string(n) + (n == 1 ? " run " : " runs "); };
  if (!tally.interrupted.empty())
    parts.push_back(count(tally.interrupted.size()) + "stopped, checkpoints written");
  if (!tally.lost.empty()) parts.push_back(count(tally.lost.size()) + "lost with their MPI rank");
  if (!tally.unanswered.empty())
    parts.push_back(count(tally.unanswered.size()) + "on ranks that did not answer");
  std::string where = "with ";
  for (const auto& part : parts) where += (&part == &parts.front() ? "" : ", ") + part;
  if (parts.empty()) where += "no run in progress";
  where += " (" + std::to_string(to_run) + " to run, " + std::to_string(finished_before) +
           " finished before); the finished runs are kept, nothing was collected";
  if (mpi != nullptr) where += "; under MPI, launch it again as before (mpirun -n K ...)";
  if (mpi != nullptr && mpi->rank() != 0) {
    where = "on MPI rank " + std::to_string(mpi->rank()) + ": " + std::to_string(tally.interrupted.size()) +
            " run(s) stopped with their checkpoints written" +
            (tally.coordinator_lost ? "; rank 0 stopped answering" : "; rank 0 reports the campaign") +
            "; launch it again as before (mpirun -n K ...)";
  }
  throw Interrupted(interrupt_signal(), where, Continuation::resume_flag);
}

CampaignOutcome run_on_ranks(const CampaignOptions& o, std::ostream& report, const MpiContext* mpi) {
  const auto started = Clock::now();
  const bool root = !mpi || mpi->rank() == 0;
  const auto plan = load_plan(o.config, o.overrides, o.law_samples);
  const auto measured = o.measured.empty() ? std::vector<MeasuredCurve>{} : read_measured(o.measured);
  check_options(o, plan);
  if (!o.html.empty()) {
    if (o.only)
      throw InputError({"--html", 0, 0}, "--only runs one run and collects nothing; leave --html out");
    html::check_page_path(o.html, "--html");  // before the runs, which take hours
  }
  // One writer (common/output_lock.hpp): a whole campaign holds DIR; an --only task holds DIR
  // shared (beside the other tasks of its job array) and its run's directory.
  std::optional<OutputLock> campaign_lock, run_lock;
  if (!on_every_rank(mpi, [&] {
        if (!root) return;
        campaign_lock.emplace(o.out, "--out",
                              o.only ? OutputLock::Mode::shared : OutputLock::Mode::exclusive);
        if (o.only)
          run_lock.emplace(run_directory(o.out, plan.runs[*o.only]), "--only " + std::to_string(*o.only));
      }))
    return CampaignOutcome{CampaignStatus::stopped, plan.runs.size()};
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
  const auto runner = runner_options(plan, o, mpi);
  const auto preparation_started = Clock::now();
  // Under MPI each rank prepares its own seeds, one at a time; locally the jobs share them out.
  const int preparation_jobs = mpi ? 1 : o.jobs;
  if (!on_every_rank(mpi, [&] {
        prepare_samples(plan, o.out, o.overrides, seeds, preparation_jobs, runner.threads_per_run);
      }))
    return outcome;
  timings.preparation = seconds_since(preparation_started);

  RunsLeft left;
  if (!on_every_rank(mpi, [&] {
        if (root) left = runs_left(plan, o);
      }))
    return outcome;
  if (root) print_header(report, plan, o, left, runner, mpi);
  const auto tally = execute_runs(plan, left.todo, left.finished_before, o, runner, mpi);
  outcome.finished_before = left.finished_before;
  outcome.ran = left.todo.size();
  if (interrupt_requested() || !tally.interrupted.empty() || !tally.lost.empty() || tally.coordinator_lost)
    stop_campaign(report, tally, left.finished_before, left.todo.size(), mpi);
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
  const auto summary = collect(plan, o.out, o.plots, measured, report, o.html);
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

}  // namespace

CampaignOutcome run_campaign(const CampaignOptions& o, std::ostream& report) {
  const auto mpi = MpiContext::start_if_launched();
  try {
    return run_on_ranks(o, report, mpi.get());
  } catch (const Interrupted& stop) {
    // Said before MPI ends: mpirun kills a rank a second after its SIGTERM, and a rank that lost
    // another ends the whole job (mpi_queue.hpp).
    if (mpi) stop.announce("bondlab campaign");
    throw;
  }
}

}  // namespace bondlab::campaign
