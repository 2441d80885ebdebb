#include "bondlab/calibration/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "bondlab/common/csv_table.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"

namespace bondlab::calibration {

std::size_t Dataset::sample_count() const noexcept {
  std::size_t count = 0;
  for (const auto& test : tests) count += test.size();
  return count;
}

std::size_t Dataset::find(std::string_view test_id) const noexcept {
  for (std::size_t i = 0; i < tests.size(); ++i) {
    if (tests[i].id() == test_id) return i;
  }
  return tests.size();
}

namespace {

namespace cl = bondlab::contactlaw;

// The text is split by the CSV layer (common/csv_table.hpp: fast-cpp-csv-parser with RFC 4180
// quoting, the delimiter chosen from the header, decimal commas, file:line:column in every error);
// this file knows what the columns of a rod test mean: roles and units from the header, the
// grouping of samples into tests, and what makes a test plausible and informative.

enum class Role {
  test_id,
  test_type,
  normal_force,
  displacement,
  force,
  rotation,
  moment,
  specimen,
  metadata
};

struct Column {
  std::string name;
  Role role = Role::metadata;
  double scale = 1.0;        // to SI, for numeric columns
  std::size_t position = 0;  // 1-based character column of the header cell
};

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Plausible magnitudes of a bonded-contact (rod) test in SI: beyond them the values are wrong
// (a unit mix-up, a corrupted file), not a stronger rod. The paper's rods fail at 2-64 kN.
constexpr double kMaxForce = 1e8;            // [N] errors above (100 MN)
constexpr double kLargeForce = 1e6;          // [N] warnings above (1 MN)
constexpr double kMaxDisplacement = 1.0;     // [m] errors above
constexpr double kLargeDisplacement = 0.05;  // [m] warnings above (50 mm)
// A bonded rod fails within milliradians; a full turn is a unit mix-up (degrees in a _rad column).
constexpr double kMaxRotation = 2.0 * 3.14159265358979323846;  // [rad] errors above
constexpr double kMaxMoment = 1e7;                             // [N*m] errors above

constexpr const char* kExpectedHeader = "test_id,test_type,normal_force_N,displacement_m,force_N";

class Parser {
 public:
  explicit Parser(const csv::Table& table) : table_(table), source_(table.source()) {}

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& message) const {
    throw InputError(SourceLocation{source_, line, column}, message);
  }
  [[noreturn]] void fail(const csv::HeaderCell& cell, const std::string& message) const {
    throw InputError(table_.header_at(cell), message);
  }

  // The roles and units of the header's columns; every column is then read (the unknown ones as
  // metadata).
  std::vector<csv::Column> header() {
    const auto& cells = table_.header();
    header_line_ = last_line_ = table_.header_line();
    // A file that starts with data has no header: say so, instead of complaining about its "names".
    const auto is_known_name = [](std::string_view name) {
      return name == "test_id" || name == "test_type" || name == "specimen" || name.starts_with("force_") ||
             name.starts_with("displacement_") || name.starts_with("normal_force_") ||
             name.starts_with("rotation_") || name.starts_with("moment_");
    };
    if (std::none_of(cells.begin(), cells.end(), [&](const auto& c) { return is_known_name(c.name); })) {
      for (const auto& cell : cells) {
        if (units::parse_number(cell.name) || csv::parse_decimal_comma(cell.name)) {
          fail(cell, "no header: line " + std::to_string(header_line_) + " holds data ('" + cell.name +
                         "' is a number); the first line must name the columns, e.g. " + kExpectedHeader);
        }
      }
    }
    std::vector<csv::Column> selection;
    for (const auto& cell : cells) {
      columns_.push_back(classify(cell));
      selection.push_back({cell.name, false});
    }
    const std::pair<Role, const char*> required[] = {{Role::test_id, "test_id"},
                                                     {Role::test_type, "test_type"},
                                                     {Role::displacement, "displacement_<unit> (m, mm, um)"},
                                                     {Role::force, "force_<unit> (N, kN)"}};
    for (const auto& [role, label] : required) {
      if (index_of(role) == columns_.size()) {
        throw InputError(
            table_.header_end(),
            std::string("missing column ") + label + "; expected a header like " + kExpectedHeader +
                (cells.size() == 1
                     ? " (the header has a single column: cells are separated by "
                       "commas, semicolons or tabs)"
                     : " (cells separated by " + csv::describe_delimiter(table_.delimiter()) + ")"));
      }
    }
    check_rotation_pair();
    return selection;
  }

  void row(const csv::Row& cells) {
    const std::size_t line_number = cells.line();
    last_line_ = line_number;
    const std::size_t id = index_of(Role::test_id), type_index = index_of(Role::test_type);
    const std::string_view test_id = cells[id], type_text = cells[type_index];
    if (test_id.empty()) cells.fail(id, "test_id: empty cell; expected a test name");

    if (current_ == nullptr || current_->id() != test_id) {
      for (const auto& test : dataset_tests_) {
        if (test.id() == test_id) {
          cells.fail(id, "test '" + std::string(test_id) + "' already ended at line " +
                             std::to_string(test.lines.back()) +
                             "; the samples of a test must be consecutive rows");
        }
      }
      const auto type = cl::parse_test_type(type_text);
      if (!type) {
        cells.fail(type_index,
                   "test_type: expected tension, compression, shear, torsion or shear_torsion, found '" +
                       std::string(type_text) + "'");
      }
      if (cl::has_rotation(*type) && index_of(Role::rotation) == columns_.size()) {
        cells.fail(type_index, "test_type: " + std::string(type_text) +
                                   " tests are rotation tests, which need the columns rotation_<unit> (" +
                                   units::accepted_symbols(units::Dimension::angle) +
                                   ") and moment_<unit> (" +
                                   units::accepted_symbols(units::Dimension::moment) +
                                   "), e.g. rotation_rad and moment_Nm; this file has neither");
      }
      dataset_tests_.emplace_back();
      current_ = &dataset_tests_.back();
      current_->curve.test_id = std::string(test_id);
      current_->curve.type = *type;
      current_->curve.normal_force = normal_force(cells, *type);
      for (std::size_t c = 0; c < columns_.size(); ++c) {
        if (columns_[c].role == Role::specimen) current_->specimen = std::string(cells[c]);
        if (columns_[c].role == Role::metadata || columns_[c].role == Role::specimen) {
          current_->metadata[columns_[c].name] = std::string(cells[c]);
        }
      }
    } else {
      const auto type = cl::parse_test_type(type_text);
      if (!type || *type != current_->type()) {
        cells.fail(type_index, "test '" + current_->id() + "' is a " +
                                   std::string(cl::to_string(current_->type())) + " test (line " +
                                   std::to_string(current_->lines.front()) + ") but this row says '" +
                                   std::string(type_text) + "'; one test_id must keep one test type");
      }
      const double f_n = normal_force(cells, *type);
      if (f_n != current_->normal_force()) {
        cells.fail(index_of(Role::normal_force),
                   "normal force of test '" + current_->id() + "' changes within the test (" +
                       format_number(current_->normal_force()) + " N before, " + format_number(f_n) +
                       " N here); expected one held normal force per test");
      }
    }
    sample(cells);
  }

  Dataset finish() {
    if (header_line_ == 0) {
      fail(1, 1, std::string("empty file; expected a header line ") + kExpectedHeader + " and samples");
    }
    if (dataset_tests_.empty()) {
      fail(last_line_ + 1, 1,
           "no samples after the header; expected at least one test with " + std::to_string(kMinimumSamples) +
               " or more samples");
    }
    for (const auto& test : dataset_tests_) check_informative(test);
    Dataset dataset;
    dataset.source = source_;
    for (auto& test : dataset_tests_) {
      if (!test.is_rotation_test()) {
        dataset.tests.push_back(std::move(test));
        continue;
      }
      for (auto& view : rotation_views(test)) dataset.tests.push_back(std::move(view));
    }
    dataset.unknown_columns = std::move(unknown_);
    dataset.warnings = unit_warnings();
    return dataset;
  }

 private:
  [[nodiscard]] std::size_t index_of(Role role) const noexcept {
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      if (columns_[i].role == role) return i;
    }
    return columns_.size();
  }

  // The role and unit of one header cell; errors for names that need a unit, unknown units and
  // duplicates.
  Column classify(const csv::HeaderCell& cell) {
    Column column{cell.name, Role::metadata, 1.0, cell.column};
    const std::string_view name = cell.name;
    auto with_unit = [&](std::string_view prefix, Role role, units::Dimension dimension) {
      if (name == prefix.substr(0, prefix.size() - 1)) {
        fail(cell, "column '" + std::string(name) + "' needs a unit suffix (" + std::string(prefix) +
                       "<unit>, unit one of " + units::accepted_symbols(dimension) + ")");
      }
      if (!name.starts_with(prefix)) return false;
      const auto symbol = name.substr(prefix.size());
      const auto scale = units::scale_to_si(symbol, dimension);
      if (!scale) {
        fail(cell, "column '" + std::string(name) + "': unknown " + std::string(units::name(dimension)) +
                       " unit '" + std::string(symbol) + "' (expected one of " +
                       units::accepted_symbols(dimension) + ")");
      }
      column.role = role;
      column.scale = *scale;
      return true;
    };
    if (name.empty()) fail(cell, "empty column name in the header");
    if (name == "test_id") {
      column.role = Role::test_id;
    } else if (name == "test_type") {
      column.role = Role::test_type;
    } else if (name == "specimen") {
      column.role = Role::specimen;
    } else if (with_unit("normal_force_", Role::normal_force, units::Dimension::force) ||
               with_unit("displacement_", Role::displacement, units::Dimension::length) ||
               with_unit("force_", Role::force, units::Dimension::force) ||
               with_unit("rotation_", Role::rotation, units::Dimension::angle) ||
               with_unit("moment_", Role::moment, units::Dimension::moment)) {
    } else {
      column.role = Role::metadata;
      // rate_<unit> is part of the contract as metadata; anything else is kept but reported.
      if (!name.starts_with("rate_")) unknown_.push_back({std::string(name), cell.column});
    }
    for (const auto& previous : columns_) {
      if (previous.name == column.name ||
          (previous.role == column.role && column.role != Role::metadata && column.role != Role::specimen)) {
        fail(cell, "column '" + column.name + "' duplicates column '" + previous.name + "' at column " +
                       std::to_string(previous.position));
      }
    }
    return column;
  }

  // The displacement and force of one row, checked and appended to the current test.
  void sample(const csv::Row& cells) {
    const std::size_t u_index = index_of(Role::displacement), f_index = index_of(Role::force);
    const double u = number(cells, u_index);
    const double f = number(cells, f_index);
    const auto& u_name = columns_[u_index].name;
    if (u < 0.0) {
      cells.fail(u_index,
                 u_name +
                     ": expected a displacement >= 0 (a magnitude along the loading direction), found '" +
                     std::string(cells[u_index]) + "'");
    }
    auto& curve = current_->curve;
    const auto& previous = current_->is_rotation_test() ? current_->rotation.slip : curve.displacement;
    if (!previous.empty() && u < previous.back()) {
      cells.fail(u_index, u_name + ": displacement runs backwards (" + std::string(cells[u_index]) +
                              " after a larger value at line " + std::to_string(current_->lines.back()) +
                              "); samples of a test must be in loading order");
    }
    if (std::fabs(f) > kMaxForce) {
      cells.fail(f_index, columns_[f_index].name + ": " + format_number(f) +
                              " N is not a plausible force for a bonded-contact test (at most " +
                              format_number(kMaxForce) + " N); check the column's unit");
    }
    if (u > kMaxDisplacement) {
      cells.fail(u_index, u_name + ": " + format_number(u) +
                              " m is not a plausible displacement for a bonded-contact test (at most " +
                              format_number(kMaxDisplacement) + " m); check the column's unit");
    }
    largest_force_ = std::max(largest_force_, std::fabs(f));
    largest_displacement_ = std::max(largest_displacement_, u);
    current_->lines.push_back(cells.line());
    if (current_->is_rotation_test()) {
      rotation_sample(cells, u, f);
      return;
    }
    // The rotation columns of a test without rotation are not used, but what they hold must be numbers.
    for (const Role role : {Role::rotation, Role::moment}) {
      const std::size_t index = index_of(role);
      if (index < columns_.size() && !cells[index].empty()) (void)number(cells, index);
    }
    curve.displacement.push_back(u);
    curve.force.push_back(f);
  }

  // A rotation test's rotation and moment (the slip and shear force are the displacement and force).
  void rotation_sample(const csv::Row& cells, double slip, double shear_force) {
    const std::size_t r_index = index_of(Role::rotation), m_index = index_of(Role::moment);
    const double theta = number(cells, r_index);
    const double moment = number(cells, m_index);
    const auto& r_name = columns_[r_index].name;
    auto& samples = current_->rotation;
    if (theta < 0.0) {
      cells.fail(r_index,
                 r_name + ": expected a rotation >= 0 (a magnitude along the loading direction), found '" +
                     std::string(cells[r_index]) + "'");
    }
    if (!samples.rotation.empty() && theta < samples.rotation.back()) {
      cells.fail(r_index, r_name + ": rotation runs backwards (" + std::string(cells[r_index]) +
                              " after a larger value at line " +
                              std::to_string(current_->lines[current_->lines.size() - 2]) +
                              "); samples of a test must be in loading order");
    }
    if (theta > kMaxRotation) {
      cells.fail(r_index, r_name + ": " + format_number(theta) +
                              " rad is not a plausible rotation for a bonded-contact test (at most " +
                              format_number(kMaxRotation) + " rad); check the column's unit");
    }
    if (std::fabs(moment) > kMaxMoment) {
      cells.fail(m_index, columns_[m_index].name + ": " + format_number(moment) +
                              " N*m is not a plausible moment for a bonded-contact test (at most " +
                              format_number(kMaxMoment) + " N*m); check the column's unit");
    }
    samples.slip.push_back(slip);
    samples.rotation.push_back(theta);
    samples.shear_force.push_back(shear_force);
    samples.moment.push_back(moment);
  }

  // A moment is measured against a rotation: one column without the other is a file cut short.
  void check_rotation_pair() const {
    const std::size_t r = index_of(Role::rotation), m = index_of(Role::moment);
    if ((r == columns_.size()) == (m == columns_.size())) return;
    const auto& present = columns_[r == columns_.size() ? m : r];
    const bool has_moment = present.role == Role::moment;
    throw InputError(
        SourceLocation{source_, header_line_, present.position},
        "column '" + present.name + "' needs a " + (has_moment ? "rotation" : "moment") +
            " column beside it (" +
            (has_moment ? "rotation_<unit>, unit one of " : "moment_<unit>, unit one of ") +
            units::accepted_symbols(has_moment ? units::Dimension::angle : units::Dimension::moment) +
            "): a rotation test measures its moment against its rotation");
  }

  // A test needs enough samples, and a force and a displacement that change: a law "calibrated" on
  // a test without them would be made of its starting values.
  void check_informative(const MeasuredTest& test) const {
    const std::size_t samples = test.lines.size();
    if (samples < kMinimumSamples) {
      fail(test.lines.front(), 1,
           "test '" + test.id() + "' has " + std::to_string(samples) + " sample" + (samples == 1 ? "" : "s") +
               "; expected at least " + std::to_string(kMinimumSamples));
    }
    const auto& r = test.rotation;
    // A torsion test measures its moment only; a shear_torsion test its shear force and its moment.
    const bool force_channel = test.type() != cl::TestType::torsion;
    if (force_channel) {
      const auto& c = test.curve;
      const auto& u = test.is_rotation_test() ? r.slip : c.displacement;
      const auto& f = test.is_rotation_test() ? r.shear_force : c.force;
      check_channel(test, f, Role::force, "force", u, Role::displacement, "displacement", " m");
    }
    if (test.is_rotation_test()) {
      check_channel(test, r.moment, Role::moment, "moment", r.rotation, Role::rotation, "rotation", " rad");
    }
  }

  void check_channel(const MeasuredTest& test, const std::vector<double>& f, Role f_role, const char* f_name,
                     const std::vector<double>& u, Role u_role, const char* u_name,
                     const char* u_unit) const {
    if (std::all_of(f.begin(), f.end(), [](double v) { return v == 0.0; })) {
      fail(test.lines.front(), columns_[index_of(f_role)].position,
           "test '" + test.id() + "': every " + f_name + " is 0 (" + std::to_string(f.size()) +
               " samples); a test without " + f_name + " carries no information (wrong column?)");
    }
    if (u.front() == u.back()) {
      fail(test.lines.front(), columns_[index_of(u_role)].position,
           "test '" + test.id() + "': the " + u_name + " never changes (" + format_number(u.front()) +
               u_unit + " in all " + std::to_string(u.size()) + " samples); the test carries no information");
    }
  }

  double number(const csv::Row& cells, std::size_t index) const {
    const std::string_view text = cells[index];
    const auto& column = columns_[index];
    if (text.empty()) cells.fail(index, column.name + ": empty cell; expected a number");
    const auto value = cells.number(index);
    if (!value) {
      const bool is_nan = text.find("nan") != std::string_view::npos ||
                          text.find("NaN") != std::string_view::npos ||
                          text.find("NAN") != std::string_view::npos;
      cells.fail(index,
                 column.name +
                     (is_nan ? ": expected a finite number, found '" : ": expected a number, found '") +
                     std::string(text) + "'");
    }
    if (!std::isfinite(*value)) {
      cells.fail(index, column.name + ": expected a finite number, found '" + std::string(text) + "'");
    }
    return *value * column.scale;
  }

  double normal_force(const csv::Row& cells, cl::TestType type) const {
    const std::size_t index = index_of(Role::normal_force);
    const bool held = type == cl::TestType::shear || cl::has_rotation(type);
    if (index == columns_.size()) {
      if (held) {
        fail(cells.line(), 1,
             std::string(cl::to_string(type)) + " test '" + std::string(cells[index_of(Role::test_id)]) +
                 "' needs the normal force it held, but the file has no normal_force_<unit> column");
      }
      return 0.0;
    }
    const std::string_view text = cells[index];
    if (text.empty()) {
      if (held) {
        cells.fail(index, columns_[index].name + ": empty cell; a " + std::string(cl::to_string(type)) +
                              " test needs the normal force it held (0 if none)");
      }
      return 0.0;
    }
    const double value = number(cells, index);
    if (std::fabs(value) > kMaxForce) {
      cells.fail(index, columns_[index].name + ": " + format_number(value) +
                            " N is not a plausible normal force for a bonded-contact test (at most " +
                            format_number(kMaxForce) + " N); check the column's unit");
    }
    if (!held && value != 0.0) {
      cells.fail(index, columns_[index].name + ": expected 0 for a " + std::string(cl::to_string(type)) +
                            " test (the normal force is the loading itself), found '" + std::string(text) +
                            "'");
    }
    return value;
  }

  // Loud warnings for values that are possible but unlikely in the declared unit (force_kN over
  // values that are in N): the user sees them, and so does every report of the calibration.
  [[nodiscard]] std::vector<std::string> unit_warnings() const {
    std::vector<std::string> warnings;
    const auto& force = columns_[index_of(Role::force)];
    const auto& displacement = columns_[index_of(Role::displacement)];
    const auto in_unit = [](double si, const Column& column) { return format_number(si / column.scale); };
    if (largest_force_ > kLargeForce) {
      warnings.push_back(force.name + ": forces up to " + in_unit(largest_force_, force) + " (" +
                         format_number(largest_force_) +
                         " N) are implausibly large for a bonded-contact test" +
                         (force.scale > 1.0 ? "; are the values in N?" : "; check the unit"));
    } else if (largest_force_ > 0.0 && largest_force_ < 1.0) {
      warnings.push_back(force.name + ": the largest force is " + in_unit(largest_force_, force) + " (" +
                         format_number(largest_force_) +
                         " N), implausibly small for a bonded-contact test; are the values in kN?");
    }
    if (largest_displacement_ > kLargeDisplacement) {
      warnings.push_back(
          displacement.name + ": displacements up to " + in_unit(largest_displacement_, displacement) + " (" +
          format_number(largest_displacement_) + " m) are implausibly large for a bonded-contact test" +
          (displacement.scale >= 1e-3 ? "; are the values in a smaller unit (mm, um)?" : ""));
    }
    return warnings;
  }

  const csv::Table& table_;
  std::string source_;
  double largest_force_ = 0.0;         // [N], |force| over all samples
  double largest_displacement_ = 0.0;  // [m]
  std::size_t header_line_ = 0;
  std::size_t last_line_ = 0;  // of the header or the last row read
  std::vector<Column> columns_;
  std::vector<UnknownColumn> unknown_;
  std::vector<MeasuredTest> dataset_tests_;  // std::vector: current_ is re-taken after each emplace_back
  MeasuredTest* current_ = nullptr;          // non-owning: the test being read
};

Dataset parse(csv::Table& table) {
  Parser parser(table);
  if (table.has_header()) {
    table.select(parser.header());
    csv::Row row;
    while (table.next(row)) parser.row(row);
  }
  return parser.finish();
}

}  // namespace

std::string moment_view_id(std::string_view test_id) { return std::string(test_id) + ":moment"; }

std::vector<MeasuredTest> rotation_views(const MeasuredTest& record) {
  const auto& r = record.rotation;
  auto view = [&](Channel channel, std::string id, const std::vector<double>& u,
                  const std::vector<double>& f) {
    MeasuredTest v;
    v.curve.test_id = std::move(id);
    v.curve.type = record.type();
    v.curve.normal_force = record.normal_force();
    v.curve.displacement = u;
    v.curve.force = f;
    v.channel = channel;
    v.source_test = record.source_test.empty() ? record.id() : record.source_test;
    v.rotation = r;
    v.specimen = record.specimen;
    v.metadata = record.metadata;
    v.lines = record.lines;
    return v;
  };
  const std::string id = record.source_test.empty() ? record.id() : record.source_test;
  std::vector<MeasuredTest> views;
  if (record.type() == cl::TestType::torsion) {
    views.push_back(view(Channel::moment, id, r.rotation, r.moment));
  } else {
    views.push_back(view(Channel::force, id, r.slip, r.shear_force));
    views.push_back(view(Channel::moment, moment_view_id(id), r.rotation, r.moment));
  }
  return views;
}

Dataset parse_rod_csv(std::string_view text, const std::string& source_name) {
  csv::Table table{std::string(text), source_name};
  return parse(table);
}

Dataset load_rod_csv(const std::filesystem::path& path) {
  auto table = csv::Table::read_file(path);
  return parse(table);
}

}  // namespace bondlab::calibration
