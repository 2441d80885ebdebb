#pragma once
// What a campaign tells an observer as it runs (CampaignOptions::observer; the Python module's
// `progress=` callable): a run started, a record of a running run, a run finished, failed or was
// stopped, with the tally of the whole campaign at that moment. The observer is called from the
// thread of the run, one call at a time. It should not throw (an exception would fail the run it
// came from): to stop the campaign it requests a stop (common/interrupt.hpp), as the Python module
// does with the exception of its callable, and the runs stop as at a signal, resumable.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace bondlab::campaign {

struct ProgressEvent {
  std::string event;  // "started", "step", "finished", "failed", "interrupted"
  std::string run;    // the run's name
  std::size_t index = 0;
  // "step" only: the running test's state (dem::BiaxialProgress).
  bool consolidating = false;
  double axial_strain = 0.0, target_strain = 0.0, q = 0.0;
  std::int64_t steps = 0;
  std::string reason;    // "failed": why; "interrupted": where it stopped
  double seconds = 0.0;  // "finished", "failed": the run's wall time
  // The campaign's tally after this event: runs of this call done, failed, stopped, running, of
  // to_run; finished_before: runs an earlier call finished (skipped).
  std::size_t done = 0, failed = 0, stopped = 0, running = 0, to_run = 0, finished_before = 0;
};

using ProgressObserver = std::function<void(const ProgressEvent&)>;

}  // namespace bondlab::campaign
