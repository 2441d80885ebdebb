#include "bondlab/dem/state.hpp"

namespace bondlab::dem {

EngineState capture(const Engine& engine) {
  return {engine.particles(),   engine.walls(), engine.contact_records(),
          engine.bond_counts(), engine.time(),  engine.steps_done()};
}

Engine restore_engine(const EngineState& state, const contactlaw::BondLaw& law,
                      const EngineSettings& settings) {
  Engine engine(state.particles, state.walls, law, settings);
  engine.restore(state.contacts, state.counts, state.time, state.steps);
  return engine;
}

}  // namespace bondlab::dem
