#pragma once
// EngineState <-> HDF5 group (private to bondlab::dem; samples and checkpoints share it).

#include <H5Cpp.h>

#include "bondlab/dem/state.hpp"

namespace bondlab::dem {
void write_state(H5::Group& group, const EngineState& state);
// Contact records as datasets contact_* (states, snapshots): the pair, the law's state (u_n, u_s,
// status and the extended law's history: slip, u_n at the break or crushing, the strength it broke
// at), the bond's reference gap and the last forces. Reading checks the pairs against the number
// of discs. A file of an earlier bondlab kept the shear spring's force (contact_spring_f_s) in
// place of u_s: `shear_is_force` (if given) says so and u_s holds that force; without it such a
// file is refused. For a law with effects (layout.extended) the rolling spring and moment
// (contact_u_r, contact_moment) and each history variable (contact_history.<effect>.<variable>, their
// order in the attribute contact_history_names) are saved too; reading fills `layout` (if given).
void write_contacts(H5::Group& group, const std::vector<ContactRecord>& contacts,
                    const ContactHistoryLayout& layout);
[[nodiscard]] std::vector<ContactRecord> read_contacts(const H5::Group& group, std::size_t discs,
                                                       bool* shear_is_force = nullptr,
                                                       ContactHistoryLayout* layout = nullptr);
// Reads x, y, r, vx, vy, theta, omega (the arrays every state and snapshot holds) into `p` and checks
// that they have one length; returns it. Throws H5::Exception otherwise.
std::size_t read_kinematics(const H5::Group& group, Particles& p);
[[nodiscard]] EngineState read_state(const H5::Group& group);
}  // namespace bondlab::dem
