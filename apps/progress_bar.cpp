#include "progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace bondlab::app {

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled), tty_(::isatty(STDERR_FILENO) != 0) {}

void ProgressBar::consolidating(const dem::BiaxialProgress& p, std::chrono::steady_clock::time_point now) {
  if (tty_ && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  std::fprintf(stderr,
               tty_ ? "\rconsolidating: step %lld, worst wall stress error %.2f%%   "
                    : "consolidating: step %lld, worst wall stress error %.2f%%\n",
               static_cast<long long>(p.steps), 100.0 * p.sigma3_error);
}

void ProgressBar::update(const dem::BiaxialProgress& p) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (p.consolidating) return consolidating(p, now);
  if (!shear_started_) {
    shear_started_ = true;
    shear_start_ = now;
    start_strain_ = p.axial_strain;
    if (tty_) std::fputc('\n', stderr);
  }
  const double fraction = std::clamp(p.axial_strain / p.target_strain, 0.0, 1.0);
  const bool final = fraction >= 1.0;
  if (tty_ ? (now - last_ < std::chrono::milliseconds(200) && !final) : (fraction < next_line_ && !final))
    return;
  last_ = now;
  next_line_ = std::floor(fraction * 10.0 + 1.0) / 10.0;
  const double elapsed = std::chrono::duration<double>(now - shear_start_).count();
  const double done = (p.axial_strain - start_strain_) / std::max(p.target_strain - start_strain_, 1e-12);
  const double eta = done > 1e-6 ? elapsed * (1.0 - done) / done : 0.0;
  const auto filled = static_cast<std::size_t>(fraction * 30.0);
  const std::string bar = std::string(filled, '#') + std::string(30 - filled, '.');
  std::fprintf(stderr, "%s[%s] eps_a %5.2f%%  q %8.2f kPa  bonds broken %6lld  ETA %4.0f s%s",
               tty_ ? "\r" : "", bar.c_str(), 100.0 * p.axial_strain, p.q / 1e3,
               static_cast<long long>(p.broken), eta, tty_ ? (final ? "\n" : "") : "\n");
}

}  // namespace bondlab::app
