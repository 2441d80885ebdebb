#pragma once
// MPI for `bondlab campaign` (optional: built when CMake finds MPI, BONDLAB_HAVE_MPI). Under
// `mpirun -n K`, rank 0 hands the runs out as a dynamic queue (one run per rank at a time, rank 0
// included, on a thread of its own), every rank writes its runs' directories, and only rank 0
// writes the collected files. Waiting ranks sleep between polls instead of spinning in MPI, so
// that K ranks on K cores leave the cores to the runs.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bondlab/campaign/runner.hpp"

namespace bondlab::campaign {

class MpiContext {
 public:
  // MPI when this process was started by an MPI launcher (mpirun, srun) and bondlab was built with
  // MPI; nullptr when not launched so. InputError when launched with several ranks by a bondlab
  // built without MPI (every rank would run the whole campaign).
  static std::unique_ptr<MpiContext> start_if_launched();
  ~MpiContext();
  MpiContext(const MpiContext&) = delete;
  MpiContext& operator=(const MpiContext&) = delete;

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  // True on every rank when `mine` is true on every rank.
  [[nodiscard]] bool all(bool mine) const;
  // The dynamic queue over `indices`: `run_here` runs one in this process; on rank 0 `progress`
  // also hears of the runs started and finished on other ranks (`names` by index).
  void run_queue(const std::vector<std::size_t>& indices,
                 const std::function<RunOutcome(std::size_t)>& run_here, Progress& progress,
                 const std::vector<std::string>& names) const;

 private:
  MpiContext(int rank, int size) : rank_(rank), size_(size) {}
  int rank_ = 0, size_ = 1;
};

// Whether this bondlab was built with MPI.
[[nodiscard]] bool built_with_mpi();

}  // namespace bondlab::campaign
