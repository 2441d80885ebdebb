#pragma once
// Running the biaxial tests of a campaign: their samples (prepared once per seed, shared by the
// runs), one run in this process (an ordinary biaxial run in DIR/runs/<name>/, resumed from its
// checkpoint when one is there, with a completion marker written last), a queue of runs on N
// threads, and the progress display (done/running/left, ETA) on stderr.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bondlab/campaign/plan.hpp"
#include "bondlab/campaign/progress_event.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/sample_file.hpp"

namespace bondlab::campaign {

struct RunnerOptions {
  std::filesystem::path out;
  bool plots = true;
  int threads_per_run = 0;              // 0: the OpenMP default (dem.threads in a run's configuration wins)
  std::int64_t kill_at_step = -1;       // testing aid
  std::optional<std::size_t> kill_run;  // ... only in this run (all runs when empty)
  int kill_signal = 9;                  // ... with this signal (SIGKILL; SIGTERM stops with a checkpoint)
  // Each run holds its directory's lock while it runs (common/output_lock.hpp); false where the
  // caller holds it already (`--only`).
  bool lock_runs = true;
};

// The completion marker of a run, DIR/runs/<name>/campaign_run.json, written last.
inline constexpr const char* kMarkerName = "campaign_run.json";

[[nodiscard]] std::filesystem::path run_directory(const std::filesystem::path& out, const RunSpec& run);
[[nodiscard]] std::filesystem::path sample_path(const Plan& plan, const std::filesystem::path& out,
                                                std::size_t seed_index);

// Prepares the samples of the given seed indices that are not there yet (DIR/samples/seed-N.h5),
// up to `jobs` at once with `threads_per_sample` OpenMP threads each (0: the OpenMP default).
// A sample already there must have been made with the same configuration (InputError otherwise).
void prepare_samples(const Plan& plan, const std::filesystem::path& out,
                     const std::vector<std::string>& cli_set, const std::vector<std::size_t>& seed_indices,
                     int jobs = 1, int threads_per_sample = 0);

struct ResolvedRun {
  dem::Config config;
  contactlaw::LawFile law;
  std::string law_origin;
  std::string sample_name;
  std::string signature;  // identifies the run's settings (checked against an existing marker)
};

// The configuration, law and signature of a run on its sample.
[[nodiscard]] ResolvedRun resolve_run(const Plan& plan, const RunSpec& run, const dem::Sample& sample,
                                      const std::string& sample_name);

enum class RunState { missing, done, failed };
struct MarkerInfo {
  RunState state = RunState::missing;
  std::string signature, reason;
  double wall_time_s = 0.0;
  bool resumed = false;
};
[[nodiscard]] MarkerInfo read_marker(const std::filesystem::path& run_dir);

// Takes a finished run of another campaign as this campaign's run `run`, instead of running it:
// the files of `source` (a run directory) hard-linked (or copied) into the run's directory under
// `out`, then a completion marker with this run's own signature, naming the source and `why`.
// Only for a run whose settings differ from the source's in nothing that changes its result: a
// specimen diagnosis's candidate with its effect switched off is the model it extends. Nothing is
// done when the run is finished already; the sample must be in out/samples. Throws
// std::runtime_error when `source` is not a finished run.
void adopt_run(const Plan& plan, const RunSpec& run, const std::filesystem::path& out,
               const std::filesystem::path& source, const std::string& why);

// Thread-safe progress display on stderr, and the observer's events (progress_event.hpp).
class Progress {
 public:
  Progress(std::size_t to_run, std::size_t skipped, bool enabled, ProgressObserver observer = {});
  void started(std::size_t index, const std::string& name);
  void fraction(std::size_t index, double fraction);
  // A record of a running test: its fraction of the target strain, and the observer's "step".
  void step(std::size_t index, const std::string& name, const dem::BiaxialProgress& state);
  void finished(std::size_t index, const std::string& name, bool ok, const std::string& reason,
                double seconds);
  // A run stopped by a signal (checkpoint written): neither done nor failed.
  void stopped(std::size_t index, const std::string& name, const std::string& where);

 private:
  void print_locked(const std::string& event);
  void notify_locked(ProgressEvent event);
  std::mutex mutex_;
  std::size_t to_run_, skipped_, done_ = 0, failed_ = 0, stopped_ = 0;
  std::map<std::size_t, double> running_;
  bool enabled_, tty_;
  ProgressObserver observer_;
  std::chrono::steady_clock::time_point start_, last_;
};

struct RunOutcome {
  bool ok = false;
  bool interrupted = false;  // stopped by a signal with its checkpoint written: resumed next time
  std::string reason;        // why it failed, or where it was interrupted
  double seconds = 0.0;
};

// Runs one test in this process (all errors are caught and become a failed outcome, recorded in
// the run's marker; a run stopped by a signal writes no marker and is resumed by the next call).
RunOutcome run_one(const Plan& plan, const RunSpec& run, const RunnerOptions& options, Progress& progress);

// Runs `indices` on `jobs` threads of this process, one run per thread at a time; after a signal
// (common/interrupt.hpp) no further run starts.
void run_local(const std::vector<std::size_t>& indices, int jobs,
               const std::function<RunOutcome(std::size_t)>& run);

}  // namespace bondlab::campaign
