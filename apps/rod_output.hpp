#pragma once
// Output of rod-test runs, shared by `rodtest` and the commands that simulate fitted laws:
// a table on stdout and, in a directory, rod_tests.csv, summary.json, envelope.csv, law.toml and
// PNG plots (curves, and the strength envelope like the paper's Fig. 11).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::app {

void print_rod_summary_table(std::ostream& out, const contactlaw::LawFile& law,
                             const std::vector<contactlaw::RodTestRun>& runs);
[[nodiscard]] nlohmann::json summary_json(const std::vector<contactlaw::RodTestRun>& runs);
void write_rod_outputs(const std::filesystem::path& directory, const contactlaw::LawFile& law,
                       const std::vector<contactlaw::RodTestRun>& runs, bool plots);
void write_json_file(const std::filesystem::path& path, const nlohmann::json& json);

}  // namespace bondlab::app
