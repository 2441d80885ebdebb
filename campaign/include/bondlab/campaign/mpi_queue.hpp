#pragma once
// MPI for `bondlab campaign` (optional: built when CMake finds MPI, BONDLAB_HAVE_MPI). Under
// `mpirun -n K`, rank 0 hands the runs out as a dynamic queue (one run per rank at a time, rank 0
// included, on a thread of its own), every rank writes its runs' directories, and only rank 0
// writes the collected files. Waiting ranks sleep between polls instead of spinning in MPI, so
// that K ranks on K cores leave the cores to the runs.
//
// Failures of ranks (docs/campaign.md, "MPI"): a worker runs its run on a second thread while its
// main thread sends rank 0 a heartbeat every second and listens for a stop. A signal on rank 0
// stops every rank's run at its next step (checkpoint written); a signal on any rank stops that
// rank's run. A rank that dies makes OpenMPI's mpirun end the job (its default): it sends SIGTERM
// to the other ranks, which checkpoint and stop. Where the job goes on without it (mpirun --mca
// orte_abort_on_non_zero_status 0), rank 0 declares a rank lost after `rank_timeout` seconds
// without a word, reports its run, lets the others finish theirs and ends every rank without
// MPI_Finalize (which would wait for the lost rank forever).

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bondlab/campaign/runner.hpp"

namespace bondlab::campaign {

// What the queue saw of the runs on other ranks (rank 0) or of rank 0 (the others).
struct QueueReport {
  std::vector<std::string> lost;         // runs whose rank was lost ("NAME (rank R)")
  std::vector<std::string> interrupted;  // runs stopped by a signal on another rank
  std::vector<std::string> unanswered;   // after a signal: runs whose rank did not report in time
  bool coordinator_lost = false;         // on a worker: rank 0 stopped answering
};

class MpiContext {
 public:
  // MPI when this process was started by an MPI launcher (mpirun, srun) and bondlab was built with
  // MPI; nullptr when not launched so. InputError when launched with several ranks by a bondlab
  // built without MPI (every rank would run the whole campaign).
  static std::unique_ptr<MpiContext> start_if_launched();
  ~MpiContext();  // MPI_Finalize, unless a rank was lost (it would wait for that rank forever)
  MpiContext(const MpiContext&) = delete;
  MpiContext& operator=(const MpiContext&) = delete;

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  // The largest of every rank's `mine`, on every rank.
  [[nodiscard]] int max(int mine) const;
  // The dynamic queue over `indices`: `run_here` runs one in this process; on rank 0 `progress`
  // also hears of the runs started and finished on other ranks (`names` by index). A rank silent
  // for `rank_timeout` seconds is lost.
  QueueReport run_queue(const std::vector<std::size_t>& indices,
                        const std::function<RunOutcome(std::size_t)>& run_here, Progress& progress,
                        const std::vector<std::string>& names, double rank_timeout) const;

 private:
  MpiContext(int rank, int size) : rank_(rank), size_(size) {}
  int rank_ = 0, size_ = 1;
  mutable bool finalize_ = true;
};

// Whether this bondlab was built with MPI.
[[nodiscard]] bool built_with_mpi();

// The rank count an MPI launcher announced in this process's environment (0: not launched so).
[[nodiscard]] int launcher_ranks();

}  // namespace bondlab::campaign
