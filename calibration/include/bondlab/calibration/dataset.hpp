#pragma once
// Measured bonded-rod curves loaded from the rod CSV contract (DESIGN.md, "Data contract"):
//
//   test_id,test_type,normal_force_N,displacement_m,force_N[,specimen][,rate_m_per_s][,...]
//
// Everything inside is SI. Replicates (same type and normal force, different test_id) stay separate
// tests: the fit sees each specimen, and the bootstrap resamples them.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {

struct MeasuredTest {
  contactlaw::RodCurve curve;  // test_id, type, normal force, displacement [m], force [N]
  std::string specimen;        // the `specimen` column if present, else empty
  // Every optional or unknown column, first value of the test, as written (e.g. rate_m_per_s).
  std::map<std::string, std::string> metadata;
  std::vector<std::size_t> lines;  // 1-based source line of each sample (same length as the curve)

  [[nodiscard]] const std::string& id() const noexcept { return curve.test_id; }
  [[nodiscard]] contactlaw::TestType type() const noexcept { return curve.type; }
  [[nodiscard]] double normal_force() const noexcept { return curve.normal_force; }
  [[nodiscard]] std::size_t size() const noexcept { return curve.force.size(); }
};

// A column the contract does not know: kept as metadata, reported to the user.
struct UnknownColumn {
  std::string name;
  std::size_t column = 0;  // 1-based
};

struct Dataset {
  std::string source;  // file name, for messages
  std::vector<MeasuredTest> tests;
  std::vector<UnknownColumn> unknown_columns;
  // Values possible but implausible for their declared unit (force_kN over values in N): shown to
  // the user and recorded in every report, so that no law is presented as calibrated without them.
  std::vector<std::string> warnings;

  [[nodiscard]] std::size_t sample_count() const noexcept;
  // Index of the test with this id, or tests.size() if there is none.
  [[nodiscard]] std::size_t find(std::string_view test_id) const noexcept;
};

// Minimum number of samples a test must have to be analysed (a line needs two, a peak three).
inline constexpr std::size_t kMinimumSamples = 3;

// Reads and validates a rod CSV file. The text is split by bondlab's CSV reader (common/csv_table.hpp:
// delimiters, quoting, decimal commas, line ends); this loader gives the columns their meaning.
// Throws bondlab::InputError naming file:line:column and what was expected for every malformed
// input (see the .cpp for the list of checks).
[[nodiscard]] Dataset load_rod_csv(const std::filesystem::path& path);
// The same on text in memory; `source_name` appears in messages.
[[nodiscard]] Dataset parse_rod_csv(std::string_view text, const std::string& source_name);

}  // namespace bondlab::calibration
