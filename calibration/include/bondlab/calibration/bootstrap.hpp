#pragma once
// A second estimate of the uncertainty: refit the model to datasets made by resampling whole tests
// with replacement (within each test condition — type and normal force — so that every resample
// still has the tests that identify each parameter). Tests, not samples, are the independent units: samples
// of one curve share the specimen, so resampling samples would understate the scatter between specimens.

#include <cstdint>
#include <string>
#include <vector>

#include "bondlab/calibration/joint_fit.hpp"

namespace bondlab::calibration {

struct BootstrapResult {
  int replicates = 0;  // fits that succeeded
  int failed = 0;
  std::vector<std::string> names;
  std::vector<double> mean, standard_error, ci95_low, ci95_high;  // percentile interval
};

// `model` holds the start values (the full-data fit) and fixed flags. Deterministic for a seed.
[[nodiscard]] BootstrapResult bootstrap_tests(const LawModel& model, const Dataset& dataset,
                                              const std::vector<AnalysedTest>& analysed, int replicates,
                                              std::uint64_t seed, JointFitOptions options = {});

}  // namespace bondlab::calibration
