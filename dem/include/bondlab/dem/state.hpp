#pragma once
// Everything needed to recreate an Engine exactly: discs, walls, contact history, bond counters,
// time. Saved in samples and checkpoints (HDF5 group "state"), so that a reloaded or resumed run
// continues bit for bit.

#include <cstdint>
#include <vector>

#include "bondlab/dem/engine.hpp"

namespace bondlab::dem {

struct EngineState {
  Particles particles;
  Walls walls;
  std::vector<ContactRecord> contacts;
  BondCounts counts;
  double time = 0.0;
  std::int64_t steps = 0;
};

[[nodiscard]] EngineState capture(const Engine& engine);
// A new engine from a saved state with the given law and settings.
[[nodiscard]] Engine restore_engine(const EngineState& state, const contactlaw::BondLaw& law,
                                    const EngineSettings& settings);

}  // namespace bondlab::dem
