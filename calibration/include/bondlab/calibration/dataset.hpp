#pragma once
// Measured bonded-rod curves loaded from the rod CSV contract (DESIGN.md, "Data contract"):
//
//   test_id,test_type,normal_force_N,displacement_m,force_N[,rotation_rad,moment_Nm][,specimen][,...]
//
// Everything inside is SI. Replicates (same type and normal force, different test_id) stay separate
// tests: the fit sees each specimen, and the bootstrap resamples them.
//
// Rotation tests (torsion, shear_torsion; the rotation and moment columns) are loading paths with two
// measured channels. The fit and the diagnosis work on one channel per MeasuredTest, so a rotation
// test becomes one *view* per channel it measures, each holding the whole path (slip and rotation
// per sample, what a simulation prescribes): a torsion test one view of its moment against its
// rotation (id as in the file), a shear_torsion test a view of its shear force against its slip (id
// as in the file) and one of its moment against its rotation (id "<test_id>:moment").

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {

// What a view's curve holds: the force along the test's direction, or the moment of a rotation test.
enum class Channel : std::uint8_t { force, moment };

// The samples of a rotation test as measured (all four channels, SI): the path a simulation
// prescribes (slip, rotation) and what the specimen answered (shear force, moment).
struct RotationSamples {
  std::vector<double> slip;         // [m]
  std::vector<double> rotation;     // [rad]
  std::vector<double> shear_force;  // [N]
  std::vector<double> moment;       // [N*m]
};

struct MeasuredTest {
  // test_id, type, normal force, displacement [m], force [N]; for a moment view, the rotation [rad]
  // as displacement and the moment [N*m] as force.
  contactlaw::RodCurve curve;
  Channel channel = Channel::force;
  std::string source_test;   // a rotation test's test_id in the file (the views' ids differ); else empty
  RotationSamples rotation;  // rotation tests only (empty otherwise)
  std::string specimen;      // the `specimen` column if present, else empty
  // Every optional or unknown column, first value of the test, as written (e.g. rate_m_per_s).
  std::map<std::string, std::string> metadata;
  std::vector<std::size_t> lines;  // 1-based source line of each sample (same length as the curve)

  [[nodiscard]] const std::string& id() const noexcept { return curve.test_id; }
  [[nodiscard]] contactlaw::TestType type() const noexcept { return curve.type; }
  [[nodiscard]] double normal_force() const noexcept { return curve.normal_force; }
  [[nodiscard]] std::size_t size() const noexcept { return curve.force.size(); }
  [[nodiscard]] bool is_rotation_test() const noexcept { return contactlaw::has_rotation(curve.type); }
  [[nodiscard]] bool is_moment() const noexcept { return channel == Channel::moment; }
  // The test type and channel as one key (2·type + 1 for a moment view): what groups tests whose
  // curves are comparable (replicates, strata, segments), in the order of the types.
  [[nodiscard]] int kind() const noexcept { return 2 * static_cast<int>(curve.type) + (is_moment() ? 1 : 0); }
};

// The id of a shear_torsion test's moment view.
[[nodiscard]] std::string moment_view_id(std::string_view test_id);
// The views of one rotation test (see above) from its samples: `record` carries the id, type, normal
// force, specimen, metadata, lines and `rotation`; its curve is ignored.
[[nodiscard]] std::vector<MeasuredTest> rotation_views(const MeasuredTest& record);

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
