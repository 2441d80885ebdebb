#pragma once
// What `bondlab biaxial` prints when a test is done: the figures of its summary, the servo and
// quasi-static measures, a WARNING per quasi-static or convergence violation (stderr), and the
// files written.

#include <filesystem>
#include <vector>

#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/convergence_check.hpp"

namespace bondlab::app {

void print_biaxial_report(const dem::BiaxialSummary& figures, const dem::BiaxialResult& result,
                          const std::vector<dem::ConvergenceChange>& changes,
                          const std::vector<dem::Halving>& halvings, const std::filesystem::path& dir,
                          bool plots);

}  // namespace bondlab::app
