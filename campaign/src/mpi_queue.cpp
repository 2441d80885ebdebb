#include "bondlab/campaign/mpi_queue.hpp"

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>

#include "bondlab/common/input_error.hpp"

#ifdef BONDLAB_HAVE_MPI
#include <mpi.h>
#endif

namespace bondlab::campaign {
namespace {

// The rank count an MPI launcher announced in the environment (OpenMPI, MPICH/PMI, SLURM's srun).
int launcher_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* value = std::getenv(name)) return std::atoi(value);
  }
  return 0;
}

}  // namespace

bool built_with_mpi() {
#ifdef BONDLAB_HAVE_MPI
  return true;
#else
  return false;
#endif
}

#ifdef BONDLAB_HAVE_MPI
namespace {
constexpr int kTagRequest = 1;
constexpr int kTagWork = 2;
constexpr auto kPoll = std::chrono::milliseconds(10);

// Waits for a non-blocking operation, sleeping between tests.
void wait_sleeping(MPI_Request& request) {
  int done = 0;
  while (true) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(kPoll);
  }
}
}  // namespace

std::unique_ptr<MpiContext> MpiContext::start_if_launched() {
  if (launcher_size() <= 0) return nullptr;
  int provided = 0;
  // Rank 0 runs its own share on a second thread that never calls MPI: FUNNELED is enough.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return std::unique_ptr<MpiContext>(new MpiContext(rank, size));
}

MpiContext::~MpiContext() { MPI_Finalize(); }

bool MpiContext::all(bool mine) const {
  int in = mine ? 1 : 0, out = 0;
  MPI_Request request;
  MPI_Iallreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD, &request);
  wait_sleeping(request);
  return out != 0;
}

void MpiContext::run_queue(const std::vector<std::size_t>& indices,
                           const std::function<RunOutcome(std::size_t)>& run_here, Progress& progress,
                           const std::vector<std::string>& names) const {
  if (rank_ != 0) {
    double message[3] = {-1.0, 0.0, 0.0};  // index finished (-1: none yet), ok, seconds
    while (true) {
      MPI_Send(message, 3, MPI_DOUBLE, 0, kTagRequest, MPI_COMM_WORLD);
      long long next = -1;
      MPI_Request request;
      MPI_Irecv(&next, 1, MPI_LONG_LONG, 0, kTagWork, MPI_COMM_WORLD, &request);
      wait_sleeping(request);
      if (next < 0) return;
      const auto outcome = run_here(static_cast<std::size_t>(next));
      message[0] = static_cast<double>(next);
      message[1] = outcome.ok ? 1.0 : 0.0;
      message[2] = outcome.seconds;
    }
  }
  std::mutex mutex;
  std::size_t position = 0;
  const auto take = [&]() -> std::optional<std::size_t> {
    const std::lock_guard lock(mutex);
    if (position < indices.size()) return indices[position++];
    return std::nullopt;
  };
  std::thread local([&] {
    while (const auto k = take()) (void)run_here(*k);
  });
  int remote = size_ - 1;
  while (remote > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(kPoll);
      continue;
    }
    double message[3];
    MPI_Recv(message, 3, MPI_DOUBLE, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (message[0] >= 0.0) {
      const auto index = static_cast<std::size_t>(message[0]);
      progress.finished(index, names.at(index), message[1] != 0.0,
                        "on rank " + std::to_string(status.MPI_SOURCE) + " (see its campaign_run.json)",
                        message[2]);
    }
    const auto next = take();
    if (next) progress.started(*next, names.at(*next) + " on rank " + std::to_string(status.MPI_SOURCE));
    long long reply = next ? static_cast<long long>(*next) : -1;
    MPI_Send(&reply, 1, MPI_LONG_LONG, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (!next) --remote;
  }
  local.join();
}

#else

std::unique_ptr<MpiContext> MpiContext::start_if_launched() {
  if (launcher_size() > 1) {
    throw InputError(
        "started by an MPI launcher with several ranks, but this bondlab was built without MPI "
        "(install libopenmpi-dev and rebuild); every rank would run the whole campaign");
  }
  return nullptr;
}
MpiContext::~MpiContext() = default;
bool MpiContext::all(bool mine) const { return mine; }
void MpiContext::run_queue(const std::vector<std::size_t>& indices,
                           const std::function<RunOutcome(std::size_t)>& run_here, Progress&,
                           const std::vector<std::string>&) const {
  for (const auto k : indices) (void)run_here(k);
}

#endif

}  // namespace bondlab::campaign
