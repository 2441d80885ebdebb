#pragma once
// Series and snapshots <-> HDF5 groups (private; results files and checkpoints share them).

#include <H5Cpp.h>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::dem {
void write_series(H5::Group& group, const std::vector<SeriesRow>& series);
[[nodiscard]] std::vector<SeriesRow> read_series(const H5::Group& group);
void write_snapshot(H5::Group& group, const Snapshot& snapshot, bool with_xdmf_arrays);
[[nodiscard]] Snapshot read_snapshot(const H5::Group& group);
}  // namespace bondlab::dem
