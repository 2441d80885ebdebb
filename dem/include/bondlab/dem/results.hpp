#pragma once
// Output of a biaxial test: results.h5 (time series, snapshots, metadata), results.xdmf (opens the
// snapshots in ParaView), series.csv. Each file is written atomically.

#include <filesystem>
#include <string>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::dem {

// Columns of series.csv (and dataset names under /series in results.h5), in order.
[[nodiscard]] const std::vector<std::string>& series_columns();
[[nodiscard]] std::string series_csv(const std::vector<SeriesRow>& series);

void write_results(const std::filesystem::path& directory, const BiaxialResult& result, const Config& config,
                   const std::string& sample_name);

}  // namespace bondlab::dem
