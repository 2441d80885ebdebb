#pragma once
// A second estimate of the uncertainty: refit the model to datasets made by resampling whole tests
// with replacement (within each test condition — type and normal force — so that every resample
// still has the tests that identify each parameter). Tests, not samples, are the independent units: samples
// of one curve share the specimen, so resampling samples would understate the scatter between specimens.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bondlab/calibration/joint_fit.hpp"

namespace bondlab::calibration {

struct BootstrapResult {
  int replicates = 0;  // fits that succeeded
  int failed = 0;
  std::vector<std::string> names;
  std::vector<double> mean, standard_error, ci95_low, ci95_high;  // percentile interval
  std::vector<std::vector<double>> samples;  // θ of every successful resample, in `names` order
};

// The bootstrap laws as CSV, one law per resample (`calibrate --bootstrap N` writes
// DIR/bootstrap_laws.csv; `campaign --law-samples FILE` reads it):
//   sample,k_t_N_per_m,k_c_N_per_m,k_s_N_per_m,R_tb_N,R_cb_N,R_s0_N,m,n,mu
// SI values with 17 significant digits; R_cb may be "inf" (the bond never crushes). Fixed
// parameters repeat their value in every row. Written atomically.
void write_bootstrap_laws_csv(const std::filesystem::path& path, const BootstrapResult& bootstrap);

// `model` holds the start values (the full-data fit) and fixed flags; `options.weights`, when set,
// the full-data fit's weights (JointFitResult::weights), which every replicate then keeps (one solve
// each). Deterministic for a seed, whatever the number of threads (0: every hardware thread).
[[nodiscard]] BootstrapResult bootstrap_tests(const LawModel& model, const Dataset& dataset,
                                              const std::vector<AnalysedTest>& analysed, int replicates,
                                              std::uint64_t seed, JointFitOptions options = {},
                                              unsigned threads = 0);

}  // namespace bondlab::calibration
