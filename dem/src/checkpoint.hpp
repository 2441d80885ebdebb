#pragma once
// The biaxial protocol's own state (everything of a run that is not in the engine) and the
// checkpoint file that holds it with the engine's state (private to bondlab::dem). A checkpoint
// (HDF5, attribute format = "bondlab-checkpoint/1", sealed) is written every
// biaxial.checkpoint_every steps; a run resumed from it continues bit for bit.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/engine.hpp"
#include "bondlab/dem/state.hpp"

namespace bondlab::dem {

// What the walls did since the previous record: the stresses summed over its steps and where the
// interval began (for the measured rates).
struct RecordInterval {
  double sum_sigma_x = 0.0, sum_sigma_y = 0.0;
  std::int64_t steps = 0;
  double start_time = 0.0, start_height = 0.0, start_width = 0.0;

  void add(const Walls& walls, double thickness) {
    sum_sigma_x += walls.sigma_x(thickness);
    sum_sigma_y += walls.sigma_y(thickness);
    ++steps;
  }
  void restart(const Engine& engine) {
    *this = RecordInterval{};
    start_time = engine.time();
    start_height = engine.walls().height();
    start_width = engine.walls().width();
  }
};

// Everything of the protocol that is not in the engine.
struct ProtocolState {
  int stage = 0;  // 0: consolidation, 1: shearing, 2: done
  BiaxialInfo info;
  double next_record = 0.0, next_snapshot = 0.0;
  // The lateral walls' servo velocities averaged over kAffineSmoothingSteps (biaxial.cpp): the
  // reference of the affine field for local damping (Walls::affine_vel) while shearing.
  std::array<double, 2> lateral_mean_velocity{0.0, 0.0};
  RecordInterval interval;  // while shearing: the steps since the last record
  std::vector<SeriesRow> series;
  std::vector<Snapshot> snapshots;
};

// Writes `state` and `ps` atomically to `path`, with `signature` (what identifies the run).
void write_checkpoint(const std::filesystem::path& path, const std::string& signature,
                      const EngineState& state, const ProtocolState& ps);
// Reads a checkpoint into `ps` (the fields write_checkpoint stores; the others are left as they are)
// and returns its engine state. InputError naming the file when it is damaged, not a checkpoint, or
// has another signature.
[[nodiscard]] EngineState read_checkpoint(const std::filesystem::path& path, const std::string& signature,
                                          ProtocolState& ps);

}  // namespace bondlab::dem
