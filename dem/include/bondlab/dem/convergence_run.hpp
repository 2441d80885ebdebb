#pragma once
// Running a biaxial test's convergence check (convergence_check.hpp): the same test from the same
// sample once per halving, each with a checkpoint of its own beside the test's (so a killed check
// resumes where it stopped and never loses the test), its series written for the user, and the
// change of each figure against the test's own.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/convergence_check.hpp"

namespace bondlab::dem {

// The halvings named on a command line (rate, damping, time_step), each once, in the order given.
// Throws InputError naming `option` for an unknown name.
[[nodiscard]] std::vector<Halving> parse_halvings(const std::vector<std::string>& names,
                                                  const std::string& option);

// The files of one halving: its checkpoint in the test's directory, its series' file name.
[[nodiscard]] std::filesystem::path halved_checkpoint(const std::filesystem::path& dir, Halving h);
[[nodiscard]] std::string halved_series_name(Halving h);

struct ConvergenceRunOptions {
  std::filesystem::path checkpoint_dir;  // where each halving keeps its checkpoint
  std::filesystem::path series_dir;      // where series_half_<name>.csv is written (atomically)
  bool resume = false;                   // continue a halving from its checkpoint when there is one
  // A progress callback for each halved run (may return an empty function).
  std::function<std::function<void(const BiaxialProgress&)>()> make_progress;
  // Told the settings of each halved run before it starts (may be empty).
  std::function<void(const std::vector<std::string>& settings)> announce;
};

// Runs `test` again once per halving from `sample`; `result` is the test's own result.
[[nodiscard]] std::vector<ConvergenceChange> run_convergence_check(const Sample& sample,
                                                                   const BiaxialRun& test,
                                                                   const BiaxialResult& result,
                                                                   const std::vector<Halving>& halvings,
                                                                   const ConvergenceRunOptions& options);

}  // namespace bondlab::dem
