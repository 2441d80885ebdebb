#pragma once
// Chooses, step by step, how many threads the engine's step runs on: the team OpenMP offers or
// one thread, whichever is measured faster on this machine now.
//
// Why: a step of a few thousand discs takes about 0.1 ms, and its threads meet at its end. Where a
// core is taken by another process (a shared machine, a laptop's background work), a thread that
// the scheduler deschedules makes its siblings wait for a whole time slice, and the team runs
// slower than one thread would; on some virtual machines two threads never pay. Neither can be
// told in advance, so the engine measures: it times the step with both teams in alternation
// (one, team, team, one: a load that drifts during the probe costs both alike), keeps the faster
// for a while, and probes again, since the machine's load changes during a long run.
// A probe costs little where the team is much slower (a descheduled sibling can make it 30× slower
// than one thread): its team window ends as soon as the team is clearly slower. While one thread
// keeps winning, probes come ever less often (up to 8× the interval); while the team runs, a step
// time well above the one the probe measured (another process arrived) starts a probe at once.
// The team changes only the time of a step, never its result (the engine's sums run in one fixed
// order on any number of threads).

#include <cstdint>

namespace bondlab::dem {

class TeamTuner {
 public:
  struct Options {
    int probe_min_steps = 8;          // each of the probe's four windows lasts at least this many steps
    double probe_min_seconds = 0.05;  // ... and this long (many time slices on a loaded machine)
    double interval_seconds = 5.0;    // time on the chosen team between two probes
    // The team is kept if its step takes below this fraction of one thread's in both its windows
    // against both of one thread's: a team that wins by the luck of one window loses.
    double team_advantage = 0.95;
    double clearly_slower = 1.25;  // a team window stops early above this multiple of one thread's step
  };

  TeamTuner() = default;
  explicit TeamTuner(Options options) : o_(options) {}

  // The team for the next step when OpenMP offers `offered` threads (1: nothing to choose).
  [[nodiscard]] int team_for_step(int offered);
  // The time of the step just run on `team` threads (the one team_for_step returned).
  void record(int team, double seconds);

  // The team chosen by the last probe (the offered team until one has finished).
  [[nodiscard]] int chosen() const noexcept { return chosen_; }
  [[nodiscard]] std::int64_t probes() const noexcept { return probes_; }
  // Mean step time of each team in the last finished probe [s] (0 before the first).
  [[nodiscard]] double one_thread_step_seconds() const noexcept { return last_one_; }
  [[nodiscard]] double team_step_seconds() const noexcept { return last_team_; }

 private:
  void start_probe();
  void finish_probe(int choice);

  Options o_;
  int offered_ = 0;
  int chosen_ = 0;
  bool probing_ = false;
  int window_ = 0;  // 0..3 while probing: one, team, team, one
  std::int64_t window_steps_ = 0;
  double window_seconds_ = 0.0;
  double one_seconds_ = 0.0, team_seconds_ = 0.0;
  double slowest_team_ = 0.0, fastest_one_ = 0.0;  // mean step of the probe's windows so far
  std::int64_t one_steps_ = 0, team_steps_ = 0;
  double since_probe_ = 0.0;       // seconds on the chosen team since the last probe
  int interval_scale_ = 1;         // the interval's multiple: doubles while one thread keeps winning
  std::int64_t steady_steps_ = 0;  // the running team's steps and time since the last check
  double steady_seconds_ = 0.0;
  std::int64_t probes_ = 0;
  double last_one_ = 0.0, last_team_ = 0.0;
};

}  // namespace bondlab::dem
