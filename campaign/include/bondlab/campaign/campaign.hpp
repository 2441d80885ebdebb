#pragma once
// A whole campaign in one call: load the plan, prepare the samples, run what is left (locally on
// `jobs` threads, as one rank of `mpirun -n K`, or one run of a job array), collect the results and
// mark the directory complete. `bondlab campaign` parses its options into CampaignOptions and maps
// the outcome to an exit code; the specimen-level calibration calls the same function once per
// generation.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "bondlab/campaign/progress_event.hpp"

namespace bondlab::campaign {

struct CampaignOptions {
  std::filesystem::path config;         // the campaign file (bondlab-campaign/1)
  std::filesystem::path out;            // its directory (rerunning into it resumes)
  std::vector<std::string> overrides;   // --set: every run, and the samples' preparation
  int jobs = 1;                         // runs at once in this process (without MPI)
  std::optional<int> threads_per_run;   // OpenMP threads of each run
  bool resume = false;                  // out must already hold a campaign
  std::optional<std::size_t> only;      // run only this run, collect nothing (job arrays)
  std::filesystem::path law_samples;    // bondlab-law-samples/1 file, or empty
  std::filesystem::path measured;       // laboratory curves to compare with, or empty
  bool plots = true;                    // PNG figures
  std::filesystem::path html;           // the collected results as one HTML page, or empty
  bool progress = true;                 // progress display on stderr
  ProgressObserver observer;            // told of every run's start, records and end (may be empty)
  double rank_timeout = 60.0;           // MPI: a rank silent this long [s] is lost (mpi_queue.hpp)
  std::int64_t kill_at_step = -1;       // testing aid: the process kills itself after this step
  std::optional<std::size_t> kill_run;  // ... in this run only
  std::optional<int> kill_rank;         // ... on this MPI rank only
  int kill_signal = 9;                  // ... with this signal (SIGKILL; SIGTERM stops with a checkpoint)
};

enum class CampaignStatus {
  complete,         // every run done, results collected, directory marked complete
  runs_failed,      // some runs failed; the collected files hold the others
  only_run_done,    // --only: the one run is done (or was before)
  only_run_failed,  // --only: the one run failed
  worker_done,      // an MPI rank other than 0: its runs are done, rank 0 collects
  stopped,          // under MPI, another rank's bad input stopped this one
};

struct CampaignOutcome {
  CampaignStatus status = CampaignStatus::complete;
  std::size_t runs = 0;             // in the plan
  std::size_t finished_before = 0;  // skipped: finished by an earlier invocation
  std::size_t ran = 0;              // run by this invocation
  std::size_t failed = 0;           // failed among all runs (collected), or among `ran` (--only)
};

// Throws InputError for bad input (the campaign file, options, a sample or run made with other
// settings, a DIR or run another process writes: common/output_lock.hpp); a run that fails is
// recorded in its directory and counted, not thrown. After a signal (common/interrupt.hpp) the
// running runs write their checkpoints and stop, nothing is collected, and run_campaign throws
// bondlab::Interrupted naming them (as it does when an MPI rank was lost with its run): calling it
// again resumes them.
CampaignOutcome run_campaign(const CampaignOptions& options, std::ostream& report);

}  // namespace bondlab::campaign
