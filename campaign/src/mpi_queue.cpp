#include "bondlab/campaign/mpi_queue.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>

#include "bondlab/common/input_error.hpp"
#include "bondlab/common/interrupt.hpp"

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

int launcher_ranks() { return launcher_size(); }

bool built_with_mpi() {
#ifdef BONDLAB_HAVE_MPI
  return true;
#else
  return false;
#endif
}

#ifdef BONDLAB_HAVE_MPI
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kTagRequest = 1;    // worker -> 0: {finished index or -1, status, seconds, no more work}
constexpr int kTagWork = 2;       // 0 -> worker: the next index, or -1: no more
constexpr int kTagHeartbeat = 3;  // both ways: "still here" (worker running; 0 to workers that wait)
constexpr int kTagStop = 4;       // 0 -> worker: stop the run in progress (a signal on rank 0)
constexpr int kTagVerdict = 5;    // 0 -> worker, at the end: 0 finalize, 1 a rank was lost: do not
constexpr auto kPoll = std::chrono::milliseconds(10);
constexpr auto kBeat = std::chrono::seconds(1);

// The status of a finished run in a request.
constexpr double kFailed = 0.0, kDone = 1.0, kInterrupted = 2.0;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Waits for a non-blocking operation, sleeping between tests.
void wait_sleeping(MPI_Request& request) {
  int done = 0;
  while (true) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(kPoll);
  }
}

// A message whose completion nobody waits for (a heartbeat): its buffer is static.
void send_heartbeat(int to) {
  static const int beat = 0;
  MPI_Request request;
  MPI_Isend(&beat, 1, MPI_INT, to, kTagHeartbeat, MPI_COMM_WORLD, &request);
  MPI_Request_free(&request);
}

// Takes whatever heartbeats and stop messages from rank 0 are waiting (a stop sets the interrupt
// flag, so that the run in progress stops at its next step with a checkpoint). True when rank 0
// said anything.
bool drain_from_root() {
  bool heard = false;
  for (const int tag : {kTagHeartbeat, kTagStop}) {
    for (int flag = 1; flag;) {
      MPI_Iprobe(0, tag, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
      if (!flag) break;
      int ignored = 0;
      MPI_Recv(&ignored, 1, MPI_INT, 0, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      heard = true;
      if (tag == kTagStop) request_interrupt(SIGTERM);
    }
  }
  return heard;
}

// Receives one value with `tag` from rank 0; false when rank 0 said nothing for `timeout` seconds.
template <class T>
bool receive_from_root(T& value, MPI_Datatype type, int tag, double timeout) {
  MPI_Request request;
  MPI_Irecv(&value, 1, type, 0, tag, MPI_COMM_WORLD, &request);
  auto heard = Clock::now();
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return true;
    if (drain_from_root()) heard = Clock::now();
    if (seconds_since(heard) > timeout) {
      MPI_Cancel(&request);
      MPI_Request_free(&request);
      return false;
    }
    std::this_thread::sleep_for(kPoll);
  }
}

}  // namespace

std::unique_ptr<MpiContext> MpiContext::start_if_launched() {
  if (launcher_size() <= 0) return nullptr;
  int provided = 0;
  // Each rank runs its run on a second thread that never calls MPI: FUNNELED is enough.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  // A failed send to a rank that died is ignored (rank 0 declares it lost) instead of aborting.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return std::unique_ptr<MpiContext>(new MpiContext(rank, size));
}

MpiContext::~MpiContext() {
  // With a rank lost, MPI_Finalize would wait for it forever, and so would mpirun for a rank that
  // ends without it: end the whole job instead (every run's checkpoint or marker is on disk).
  if (finalize_)
    MPI_Finalize();
  else
    MPI_Abort(MPI_COMM_WORLD, kExitInterrupted);
}

int MpiContext::max(int mine) const {
  int out = 0;
  MPI_Request request;
  MPI_Iallreduce(&mine, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &request);
  wait_sleeping(request);
  return out;
}

namespace {

// A worker: asks rank 0 for a run, runs it on a second thread while this one sends heartbeats and
// listens for a stop, reports it and asks again, until rank 0 has no more.
QueueReport work_for_root(const std::function<RunOutcome(std::size_t)>& run_here, double timeout,
                          bool& finalize) {
  QueueReport report;
  double message[4] = {-1.0, 0.0, 0.0, 0.0};
  while (true) {
    MPI_Send(message, 4, MPI_DOUBLE, 0, kTagRequest, MPI_COMM_WORLD);
    long long next = -1;
    if (!receive_from_root(next, MPI_LONG_LONG, kTagWork, timeout)) {
      report.coordinator_lost = true;
      finalize = false;
      return report;
    }
    if (next < 0) break;
    if (interrupt_requested()) {  // stopped before it began: hand it back untouched
      message[0] = static_cast<double>(next);
      message[1] = kInterrupted;
      message[2] = 0.0;
      message[3] = 1.0;
      continue;
    }
    std::atomic<bool> finished{false};
    RunOutcome outcome;
    std::thread runner([&] {
      outcome = run_here(static_cast<std::size_t>(next));
      finished = true;
    });
    for (auto beat = Clock::now(); !finished;) {
      std::this_thread::sleep_for(kPoll);
      (void)drain_from_root();
      if (Clock::now() - beat > kBeat) {
        send_heartbeat(0);
        beat = Clock::now();
      }
    }
    runner.join();
    message[0] = static_cast<double>(next);
    message[1] = outcome.ok ? kDone : (outcome.interrupted ? kInterrupted : kFailed);
    message[2] = outcome.seconds;
    message[3] = interrupt_requested() ? 1.0 : 0.0;  // stopped: no further run here
  }
  int verdict = 0;
  if (!receive_from_root(verdict, MPI_INT, kTagVerdict, timeout)) {
    report.coordinator_lost = true;
    verdict = 1;
  }
  finalize = verdict == 0;
  return report;
}

struct Peer {
  long long run = -1;  // the run it holds, -1: none
  Clock::time_point heard = Clock::now();
  bool released = false, lost = false;
};

// After a signal, how long rank 0 waits for the other ranks' runs to report their stop once its
// own has stopped [s]: they got the signal too (mpirun forwards it) and checkpoint in parallel.
constexpr double kStopGrace = 0.5;

// Sends `value` with `tag` to the workers `to` selects, without waiting: a rank that died
// does not hold rank 0 up (a blocking send to it might never return).
template <class Select>
void send_to_workers(const std::vector<Peer>& peers, int tag, int value, Select to) {
  static int values[8] = {0, 1, 2, 3, 4, 5, 6, 7};  // static buffers: nobody waits for completion
  for (std::size_t r = 1; r < peers.size(); ++r) {
    if (!to(peers[r])) continue;
    MPI_Request request;
    MPI_Isend(&values[value & 7], 1, MPI_INT, static_cast<int>(r), tag, MPI_COMM_WORLD, &request);
    MPI_Request_free(&request);
  }
}

std::string rank_name(int r) { return " (rank " + std::to_string(r) + ")"; }

// Rank 0's side of the queue: the workers' states, the runs they hold and what they reported.
struct Coordinator {
  std::vector<Peer> peers;
  int active;  // workers neither released nor lost
  QueueReport report;
  Progress& progress;
  const std::vector<std::string>& names;
  double rank_timeout;
  const std::function<std::optional<std::size_t>()>& take;

  // After a signal: the runs of the workers that did not answer in time.
  void record_unanswered() {
    for (std::size_t r = 1; r < peers.size(); ++r)
      if (peers[r].run >= 0 && !peers[r].released && !peers[r].lost)
        report.unanswered.push_back(names.at(static_cast<std::size_t>(peers[r].run)) +
                                    rank_name(static_cast<int>(r)));
  }

  // The workers that wait for the verdict hear from rank 0 now and then.
  void beat_released() const {
    for (std::size_t r = 1; r < peers.size(); ++r)
      if (peers[r].released) send_heartbeat(static_cast<int>(r));
  }

  // A worker silent for longer than the timeout is lost, with the run it held.
  void declare_silent_lost() {
    for (std::size_t r = 1; r < peers.size(); ++r) {
      auto& peer = peers[r];
      if (peer.released || peer.lost || seconds_since(peer.heard) <= rank_timeout) continue;
      peer.lost = true;
      --active;
      if (peer.run >= 0) {
        const auto index = static_cast<std::size_t>(peer.run);
        report.lost.push_back(names.at(index) + rank_name(static_cast<int>(r)));
        progress.stopped(index, names.at(index),
                         "lost with rank " + std::to_string(r) + " (no word for " +
                             std::to_string(static_cast<int>(rank_timeout)) + " s)");
      }
    }
  }

  // The run a request reports as finished (or stopped), if any.
  void record_finished(int r, const double (&message)[4]) {
    if (message[0] < 0.0) return;
    const auto index = static_cast<std::size_t>(message[0]);
    if (message[1] == kInterrupted) {
      report.interrupted.push_back(names.at(index) + rank_name(r));
      progress.stopped(index, names.at(index), "on rank " + std::to_string(r) + " (checkpoint written)");
    } else {
      progress.finished(index, names.at(index), message[1] == kDone,
                        "on rank " + std::to_string(r) + " (see its campaign_run.json)", message[2]);
    }
  }

  // One message from a worker: a heartbeat, or a request (its last run's outcome) answered with
  // the next run or -1: no more.
  void serve(const MPI_Status& status) {
    const int r = status.MPI_SOURCE;
    auto& peer = peers[r];
    peer.heard = Clock::now();
    if (status.MPI_TAG != kTagRequest) {  // a heartbeat
      int ignored = 0;
      MPI_Recv(&ignored, 1, MPI_INT, r, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return;
    }
    double message[4];
    MPI_Recv(message, 4, MPI_DOUBLE, r, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (peer.lost) return;  // declared lost before it spoke again: it gets nothing more
    record_finished(r, message);
    peer.run = -1;
    const auto next = message[3] != 0.0 ? std::nullopt : take();
    if (next) {
      peer.run = static_cast<long long>(*next);
      progress.started(*next, names.at(*next) + " on rank " + std::to_string(r));
    } else {
      peer.released = true;
      --active;
    }
    long long reply = next ? static_cast<long long>(*next) : -1;
    MPI_Send(&reply, 1, MPI_LONG_LONG, r, kTagWork, MPI_COMM_WORLD);
  }
};

}  // namespace

QueueReport MpiContext::run_queue(const std::vector<std::size_t>& indices,
                                  const std::function<RunOutcome(std::size_t)>& run_here, Progress& progress,
                                  const std::vector<std::string>& names, double rank_timeout) const {
  if (rank_ != 0) return work_for_root(run_here, rank_timeout, finalize_);
  std::mutex mutex;
  std::size_t position = 0;
  const std::function<std::optional<std::size_t>()> take = [&]() -> std::optional<std::size_t> {
    const std::lock_guard lock(mutex);
    if (position < indices.size() && !interrupt_requested()) return indices[position++];
    return std::nullopt;
  };
  std::atomic<bool> local_done{false};
  std::thread local([&] {
    while (const auto k = take()) (void)run_here(*k);
    local_done = true;
  });
  Coordinator c{
      std::vector<Peer>(static_cast<std::size_t>(size_)), size_ - 1, {}, progress, names, rank_timeout, take};
  bool stops_sent = false;
  std::optional<Clock::time_point> stopped_here;  // when this rank's own run stopped after a signal
  for (auto beat = Clock::now(); c.active > 0;) {
    if (interrupt_requested() && !stops_sent) {
      send_to_workers(c.peers, kTagStop, 1, [](const Peer& p) { return p.run >= 0 && !p.lost; });
      stops_sent = true;
    }
    if (stops_sent && local_done && !stopped_here) stopped_here = Clock::now();
    if (stopped_here && seconds_since(*stopped_here) > kStopGrace) {
      // mpirun kills the job a second after its SIGTERM: report now what did not answer.
      c.record_unanswered();
      break;
    }
    if (Clock::now() - beat > kBeat) {
      c.beat_released();
      beat = Clock::now();
    }
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (flag) {
      c.serve(status);
    } else {
      c.declare_silent_lost();
      std::this_thread::sleep_for(kPoll);
    }
  }
  // Every worker is released or lost (or, after a signal, did not answer in time): tell the
  // released ones whether MPI_Finalize can complete.
  const int verdict = c.report.lost.empty() && c.report.unanswered.empty() ? 0 : 1;
  send_to_workers(c.peers, kTagVerdict, verdict, [](const Peer& p) { return p.released; });
  if (verdict != 0) finalize_ = false;
  local.join();
  return c.report;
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
int MpiContext::max(int mine) const { return mine; }
QueueReport MpiContext::run_queue(const std::vector<std::size_t>& indices,
                                  const std::function<RunOutcome(std::size_t)>& run_here, Progress&,
                                  const std::vector<std::string>&, double) const {
  for (const auto k : indices)
    if (!interrupt_requested()) (void)run_here(k);
  return {};
}

#endif

}  // namespace bondlab::campaign
