#pragma once
// The progress display of a biaxial test on stderr: the consolidation's stress error, then a bar
// of the axial strain with q, bonds broken and the time left. On a terminal it redraws one line
// (at most five times a second); otherwise it prints a line per tenth of the strain, for logs.

#include <chrono>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::app {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  void update(const dem::BiaxialProgress& p);

 private:
  void consolidating(const dem::BiaxialProgress& p, std::chrono::steady_clock::time_point now);
  bool enabled_, tty_;
  bool shear_started_ = false;
  double start_strain_ = 0.0, next_line_ = 0.0;
  std::chrono::steady_clock::time_point last_{}, shear_start_{};
};

}  // namespace bondlab::app
