#pragma once
// EngineState <-> HDF5 group (private to bondlab::dem; samples and checkpoints share it).

#include <H5Cpp.h>

#include "bondlab/dem/state.hpp"

namespace bondlab::dem {
void write_state(H5::Group& group, const EngineState& state);
// Contact records as datasets contact_* (states, snapshots); reading checks the pairs against
// the number of discs.
void write_contacts(H5::Group& group, const std::vector<ContactRecord>& contacts);
[[nodiscard]] std::vector<ContactRecord> read_contacts(const H5::Group& group, std::size_t discs);
// Reads x, y, r, vx, vy, theta, omega (the arrays every state and snapshot holds) into `p` and checks
// that they have one length; returns it. Throws H5::Exception otherwise.
std::size_t read_kinematics(const H5::Group& group, Particles& p);
[[nodiscard]] EngineState read_state(const H5::Group& group);
}  // namespace bondlab::dem
