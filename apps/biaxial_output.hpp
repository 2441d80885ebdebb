#pragma once
// The files of one biaxial test in its directory, shared by `bondlab biaxial` and `bondlab campaign`
// so that a campaign's runs are ordinary biaxial runs: results.h5, results.xdmf, series.csv
// (dem::write_results), summary.json and, optionally, the three PNG plots.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::app {

// q–ε_a, ε_v–ε_a and bonds broken–ε_a from DIR/series.csv.
void write_biaxial_plots(const std::filesystem::path& dir);

// The content of summary.json.
[[nodiscard]] nlohmann::json biaxial_summary(const dem::BiaxialResult& result, const dem::Config& config,
                                             const std::string& sample_name, std::size_t discs);

// Writes every output file (each atomically), then removes `checkpoint` (the test is complete;
// the results hold everything). Returns the summary written.
nlohmann::json write_biaxial_outputs(const std::filesystem::path& dir, const dem::BiaxialResult& result,
                                     const dem::Config& config, const std::string& sample_name,
                                     std::size_t discs, bool plots, const std::filesystem::path& checkpoint);

}  // namespace bondlab::app
