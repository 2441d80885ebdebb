#include "bondlab/dem/team_tuner.hpp"

#include <algorithm>

namespace bondlab::dem {

void TeamTuner::start_probe() {
  probing_ = true;
  window_ = 0;
  window_steps_ = 0;
  window_seconds_ = 0.0;
  one_seconds_ = team_seconds_ = 0.0;
  one_steps_ = team_steps_ = 0;
  slowest_team_ = 0.0;
  fastest_one_ = 0.0;
}

void TeamTuner::finish_probe(int choice) {
  probing_ = false;
  since_probe_ = 0.0;
  steady_steps_ = 0;
  steady_seconds_ = 0.0;
  ++probes_;
  interval_scale_ = choice == 1 && chosen_ == 1 ? std::min(2 * interval_scale_, 8) : 1;
  chosen_ = choice;
}

int TeamTuner::team_for_step(int offered) {
  if (offered <= 1) {
    offered_ = offered;
    chosen_ = 1;
    probing_ = false;
    return 1;
  }
  if (offered != offered_) {  // first step, or the offered team changed (omp_set_num_threads)
    offered_ = offered;
    chosen_ = offered;
    interval_scale_ = 1;
    start_probe();
  }
  if (probing_) return window_ == 0 || window_ == 3 ? 1 : offered_;
  return chosen_;
}

void TeamTuner::record(int team, double seconds) {
  if (offered_ <= 1) return;
  if (!probing_) {
    since_probe_ += seconds;
    if (since_probe_ >= o_.interval_seconds * interval_scale_) {
      start_probe();
      return;
    }
    // On the team: a run of steps well slower than the probe measured starts a probe now.
    if (chosen_ > 1) {
      ++steady_steps_;
      steady_seconds_ += seconds;
      if (steady_steps_ >= o_.probe_min_steps && steady_seconds_ >= o_.probe_min_seconds) {
        const bool slowed =
            steady_seconds_ > o_.clearly_slower * last_team_ * static_cast<double>(steady_steps_);
        steady_steps_ = 0;
        steady_seconds_ = 0.0;
        if (slowed) start_probe();
      }
    }
    return;
  }
  ++window_steps_;
  window_seconds_ += seconds;
  if (team == 1) {
    one_seconds_ += seconds;
    ++one_steps_;
  } else {
    team_seconds_ += seconds;
    ++team_steps_;
  }
  // A team clearly slower than one thread ends the probe at once (half a window is enough).
  if (team > 1 && one_steps_ > 0 && 2 * team_steps_ >= o_.probe_min_steps &&
      team_seconds_ * static_cast<double>(one_steps_) >
          o_.clearly_slower * one_seconds_ * static_cast<double>(team_steps_)) {
    last_one_ = one_seconds_ / static_cast<double>(one_steps_);
    last_team_ = team_seconds_ / static_cast<double>(team_steps_);
    finish_probe(1);
    return;
  }
  if (window_steps_ < o_.probe_min_steps || window_seconds_ < o_.probe_min_seconds) return;
  const double window_mean = window_seconds_ / static_cast<double>(window_steps_);
  if (team > 1) {
    slowest_team_ = std::max(slowest_team_, window_mean);
  } else {
    fastest_one_ = fastest_one_ > 0.0 ? std::min(fastest_one_, window_mean) : window_mean;
  }
  window_steps_ = 0;
  window_seconds_ = 0.0;
  if (++window_ < 4) return;
  // Mean step time of each team over its two windows.
  if (one_steps_ == 0 || team_steps_ == 0) {  // a capped team ran instead: keep the choice
    finish_probe(chosen_);
    return;
  }
  last_one_ = one_seconds_ / static_cast<double>(one_steps_);
  last_team_ = team_seconds_ / static_cast<double>(team_steps_);
  finish_probe(slowest_team_ > 0.0 && slowest_team_ < o_.team_advantage * fastest_one_ ? offered_ : 1);
}

}  // namespace bondlab::dem
