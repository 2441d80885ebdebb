#pragma once
// The files of one biaxial test in its directory, shared by `bondlab biaxial` and `bondlab campaign`
// so that a campaign's runs are ordinary biaxial runs: results.h5, results.xdmf, series.csv
// (dem::write_results), summary.json (dem::summarize, each figure with its definition) and,
// optionally, the three PNG plots.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/convergence_check.hpp"

namespace bondlab::dem {

// The three plots of a test, titled with sigma3, R_tb and the sample; axes end where the data end.
void write_biaxial_plots(const std::filesystem::path& dir, const std::string& title,
                         std::int64_t bonds_formed);

// summary.json: every figure with its unit in the key and its definition under "definitions".
[[nodiscard]] nlohmann::json biaxial_summary_json(const dem::BiaxialSummary& figures,
                                                  const dem::BiaxialResult& result, const dem::Config& config,
                                                  const std::string& sample_name, const std::string& origin,
                                                  const contactlaw::LawFile& law, std::size_t discs);

// summary.json's "convergence" object (and its definition) for the halvings run with the test.
[[nodiscard]] nlohmann::json convergence_json(const std::vector<dem::ConvergenceChange>& changes);

// Writes every output file (each atomically), then removes `checkpoint` (the test is complete;
// the results hold everything). `extra` (an object) is merged into summary.json, its
// "definitions" into the summary's. Returns the summary's figures.
dem::BiaxialSummary write_biaxial_outputs(const std::filesystem::path& dir, const dem::BiaxialResult& result,
                                          const dem::Config& config, const std::string& sample_name,
                                          const std::string& origin, const contactlaw::LawFile& law,
                                          std::size_t discs, bool plots,
                                          const std::filesystem::path& checkpoint,
                                          const nlohmann::json& extra = nlohmann::json::object());

}  // namespace bondlab::dem
