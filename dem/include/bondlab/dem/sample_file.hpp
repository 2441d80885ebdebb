#pragma once
// A prepared sample on disk (HDF5, attribute format = "bondlab-sample/1"): the configuration it
// was made with, the engine state after the 1D compression (unbonded: bonds are formed by each
// test with its own R_tb, as the paper formed them after the 12.5 kPa stage) and the preparation
// report. Several biaxial tests share one sample file, as in the paper.

#include <filesystem>
#include <string>

#include "bondlab/dem/config.hpp"
#include "bondlab/dem/grading.hpp"
#include "bondlab/dem/state.hpp"

namespace bondlab::dem {

struct PreparationReport {
  GradingStats grading;
  double height = 0.0;          // sample height after the 1D compression [m]
  double void_ratio_ucm = 0.0;  // planar void ratio after under-compaction
  double void_ratio = 0.0;      // after the 1D compression at `pressure`
  double sigma_y = 0.0;         // vertical stress reached [Pa]
  double friction_1d = 0.0;     // μ used during the 1D compression (calibrated, see preparation.hpp)
  double unbalanced_force_ratio = 0.0;
  double coordination = 0.0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
};

struct Sample {
  Config config;
  EngineState state;
  PreparationReport report;
};

inline constexpr const char* kSampleFormat = "bondlab-sample/1";

// Written atomically.
void write_sample(const std::filesystem::path& path, const Sample& sample);
// InputError (naming the file) when the file is missing, not HDF5 or not a bondlab sample.
[[nodiscard]] Sample read_sample(const std::filesystem::path& path);

}  // namespace bondlab::dem
