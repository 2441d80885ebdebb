#pragma once
// EngineState <-> HDF5 group (private to bondlab::dem; samples and checkpoints share it).

#include <H5Cpp.h>

#include "bondlab/dem/state.hpp"

namespace bondlab::dem {
void write_state(H5::Group& group, const EngineState& state);
[[nodiscard]] EngineState read_state(const H5::Group& group);
}  // namespace bondlab::dem
