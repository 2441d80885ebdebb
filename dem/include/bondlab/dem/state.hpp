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
  // Read from a file of an earlier bondlab, whose contacts kept the shear spring's force instead
  // of its elastic displacement (in state.u_s): restore_engine converts it with the law's k_s.
  bool shear_history_is_force = false;
  ContactHistoryLayout layout;  // what the contacts carry beyond the base law's state
};

[[nodiscard]] EngineState capture(const Engine& engine);
// A new engine from a saved state with the given law and settings. A state saved with a law without
// effects starts the effects' history at its declared values; one saved with effects must carry the
// history of the same effects (std::invalid_argument naming both lists otherwise).
[[nodiscard]] Engine restore_engine(const EngineState& state, const contactlaw::AnyLaw& law,
                                    const EngineSettings& settings);

// The same state with its discs renumbered in strips one largest diameter high, bottom to top,
// each strip left to right, and the contacts renumbered with them (the physics is unchanged: a
// contact's history does not depend on which disc is i). Neighbours then have nearby numbers, which
// keeps the contact loop in cache and makes the engine's thread ranges meet at few contacts
// (random numbering within a layer made one contact in ten cross between two threads).
[[nodiscard]] EngineState spatially_ordered(const EngineState& state);

}  // namespace bondlab::dem
