#include "bondlab/calibration/dataset.hpp"

// GCC warns about a strncpy inside the third-party header; the truncation there is intended.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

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

// Why io::LineReader and not io::CSVReader<N>: CSVReader fixes the column count and names at compile
// time and reports errors by column *name*. The contract has optional and unknown columns whose number
// is only known from the header, and every error must name the character column of the bad cell.
// So fast-cpp-csv-parser does the buffered line splitting (it handles long files, \r\n and a missing
// final newline) and the cells are split and parsed here, where their positions are known.

enum class Role { test_id, test_type, normal_force, displacement, force, specimen, metadata };

struct Column {
  std::string name;
  Role role = Role::metadata;
  double scale = 1.0;        // to SI, for numeric columns
  std::size_t position = 0;  // 1-based character column of the header cell
};

struct Cell {
  std::string_view text;   // trimmed
  std::size_t column = 0;  // 1-based character column where the cell starts
};

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') text = text.substr(1, text.size() - 2);
  return text;
}

std::vector<Cell> split(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::string_view raw = line.substr(start, end - start);
    std::size_t leading = 0;
    while (leading < raw.size() && (raw[leading] == ' ' || raw[leading] == '\t')) ++leading;
    cells.push_back({trim(raw), start + leading + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

bool blank_or_comment(std::string_view line) {
  const auto text = trim(line);
  return text.empty() || text.front() == '#';
}

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

constexpr const char* kExpectedHeader = "test_id,test_type,normal_force_N,displacement_m,force_N";

class Parser {
 public:
  Parser(std::string source, bool ends_with_newline)
      : source_(std::move(source)), ends_with_newline_(ends_with_newline) {}

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& message) const {
    throw InputError(SourceLocation{source_, line, column}, message);
  }

  void header(std::string_view line, std::size_t line_number) {
    header_line_ = line_number;
    const auto cells = split(line);
    for (const auto& cell : cells) {
      Column column{std::string(cell.text), Role::metadata, 1.0, cell.column};
      const std::string_view name = cell.text;
      auto with_unit = [&](std::string_view prefix, Role role, units::Dimension dimension) {
        if (name == prefix.substr(0, prefix.size() - 1)) {
          fail(line_number, cell.column,
               "column '" + std::string(name) + "' needs a unit suffix (" + std::string(prefix) +
                   "<unit>, unit one of " + units::accepted_symbols(dimension) + ")");
        }
        if (!name.starts_with(prefix)) return false;
        const auto symbol = name.substr(prefix.size());
        const auto scale = units::scale_to_si(symbol, dimension);
        if (!scale) {
          fail(line_number, cell.column,
               "column '" + std::string(name) + "': unknown " + std::string(units::name(dimension)) +
                   " unit '" + std::string(symbol) + "' (expected one of " +
                   units::accepted_symbols(dimension) + ")");
        }
        column.role = role;
        column.scale = *scale;
        return true;
      };
      if (name.empty()) fail(line_number, cell.column, "empty column name in the header");
      if (name == "test_id") {
        column.role = Role::test_id;
      } else if (name == "test_type") {
        column.role = Role::test_type;
      } else if (name == "specimen") {
        column.role = Role::specimen;
      } else if (with_unit("normal_force_", Role::normal_force, units::Dimension::force) ||
                 with_unit("displacement_", Role::displacement, units::Dimension::length) ||
                 with_unit("force_", Role::force, units::Dimension::force)) {
      } else {
        column.role = Role::metadata;
        // rate_<unit> is part of the contract as metadata; anything else is kept but reported.
        if (!name.starts_with("rate_")) unknown_.push_back({std::string(name), cell.column});
      }
      for (const auto& previous : columns_) {
        if (previous.name == column.name || (previous.role == column.role && column.role != Role::metadata &&
                                             column.role != Role::specimen)) {
          fail(line_number, cell.column,
               "column '" + column.name + "' duplicates column '" + previous.name + "' at column " +
                   std::to_string(previous.position));
        }
      }
      columns_.push_back(std::move(column));
    }
    const std::pair<Role, const char*> required[] = {{Role::test_id, "test_id"},
                                                     {Role::test_type, "test_type"},
                                                     {Role::displacement, "displacement_<unit> (m, mm, um)"},
                                                     {Role::force, "force_<unit> (N, kN)"}};
    for (const auto& [role, label] : required) {
      if (index_of(role) == columns_.size()) {
        fail(line_number, line.size() + 1,
             std::string("missing column ") + label + "; expected a header like " + kExpectedHeader);
      }
    }
  }

  void row(std::string_view line, std::size_t line_number, bool last_line) {
    const auto cells = split(line);
    if (cells.size() < columns_.size()) {
      const bool truncated = last_line && !ends_with_newline_;
      fail(line_number, line.size() + 1,
           (truncated ? "truncated last line: " : "") + std::string("expected ") +
               std::to_string(columns_.size()) + " cells as in the header, found " +
               std::to_string(cells.size()) + (truncated ? " (the file ends in the middle of a line)" : ""));
    }
    if (cells.size() > columns_.size()) {
      fail(line_number, cells[columns_.size()].column,
           "expected " + std::to_string(columns_.size()) + " cells as in the header, found " +
               std::to_string(cells.size()));
    }
    const auto& id_cell = cells[index_of(Role::test_id)];
    if (id_cell.text.empty()) fail(line_number, id_cell.column, "test_id: empty cell; expected a test name");
    const auto& type_cell = cells[index_of(Role::test_type)];

    if (current_ == nullptr || current_->id() != id_cell.text) {
      for (const auto& test : dataset_tests_) {
        if (test.id() == id_cell.text) {
          fail(line_number, id_cell.column,
               "test '" + std::string(id_cell.text) + "' already ended at line " +
                   std::to_string(test.lines.back()) + "; the samples of a test must be consecutive rows");
        }
      }
      const auto type = cl::parse_test_type(type_cell.text);
      if (!type) {
        fail(
            line_number, type_cell.column,
            "test_type: expected tension, compression or shear, found '" + std::string(type_cell.text) + "'");
      }
      dataset_tests_.emplace_back();
      current_ = &dataset_tests_.back();
      current_->curve.test_id = std::string(id_cell.text);
      current_->curve.type = *type;
      current_->curve.normal_force = normal_force(cells, line_number, *type);
      for (std::size_t c = 0; c < columns_.size(); ++c) {
        if (columns_[c].role == Role::specimen) current_->specimen = std::string(cells[c].text);
        if (columns_[c].role == Role::metadata || columns_[c].role == Role::specimen) {
          current_->metadata[columns_[c].name] = std::string(cells[c].text);
        }
      }
    } else {
      const auto type = cl::parse_test_type(type_cell.text);
      if (!type || *type != current_->type()) {
        fail(line_number, type_cell.column,
             "test '" + current_->id() + "' is a " + std::string(cl::to_string(current_->type())) +
                 " test (line " + std::to_string(current_->lines.front()) + ") but this row says '" +
                 std::string(type_cell.text) + "'; one test_id must keep one test type");
      }
      const double f_n = normal_force(cells, line_number, *type);
      if (f_n != current_->normal_force()) {
        const auto& cell = cells[index_of(Role::normal_force)];
        fail(line_number, cell.column,
             "normal force of test '" + current_->id() + "' changes within the test (" +
                 format_number(current_->normal_force()) + " N before, " + format_number(f_n) +
                 " N here); expected one held normal force per test");
      }
    }
    const double u = number(cells, Role::displacement, line_number);
    const double f = number(cells, Role::force, line_number);
    const auto& u_cell = cells[index_of(Role::displacement)];
    if (u < 0.0) {
      fail(line_number, u_cell.column,
           columns_[index_of(Role::displacement)].name +
               ": expected a displacement >= 0 (a magnitude along the "
               "loading direction), found '" +
               std::string(u_cell.text) + "'");
    }
    auto& curve = current_->curve;
    if (!curve.displacement.empty() && u < curve.displacement.back()) {
      fail(line_number, u_cell.column,
           columns_[index_of(Role::displacement)].name + ": displacement runs backwards (" +
               std::string(u_cell.text) + " after a larger value at line " +
               std::to_string(current_->lines.back()) + "); samples of a test must be in loading order");
    }
    curve.displacement.push_back(u);
    curve.force.push_back(f);
    current_->lines.push_back(line_number);
  }

  Dataset finish(std::size_t last_line) {
    if (header_line_ == 0) {
      fail(1, 1, std::string("empty file; expected a header line ") + kExpectedHeader + " and samples");
    }
    if (dataset_tests_.empty()) {
      fail(last_line + 1, 1,
           "no samples after the header; expected at least one test with " + std::to_string(kMinimumSamples) +
               " or more samples");
    }
    for (const auto& test : dataset_tests_) {
      if (test.size() < kMinimumSamples) {
        fail(test.lines.front(), 1,
             "test '" + test.id() + "' has " + std::to_string(test.size()) + " sample" +
                 (test.size() == 1 ? "" : "s") + "; expected at least " + std::to_string(kMinimumSamples));
      }
    }
    Dataset dataset;
    dataset.source = source_;
    dataset.tests = std::move(dataset_tests_);
    dataset.unknown_columns = std::move(unknown_);
    return dataset;
  }

  [[nodiscard]] bool has_header() const noexcept { return header_line_ != 0; }

 private:
  [[nodiscard]] std::size_t index_of(Role role) const noexcept {
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      if (columns_[i].role == role) return i;
    }
    return columns_.size();
  }

  double number(const std::vector<Cell>& cells, Role role, std::size_t line_number) const {
    const std::size_t index = index_of(role);
    const auto& cell = cells[index];
    const auto& column = columns_[index];
    if (cell.text.empty()) fail(line_number, cell.column, column.name + ": empty cell; expected a number");
    const auto value = units::parse_number(cell.text);
    if (!value) {
      const bool is_nan = cell.text.find("nan") != std::string_view::npos ||
                          cell.text.find("NaN") != std::string_view::npos ||
                          cell.text.find("NAN") != std::string_view::npos;
      fail(line_number, cell.column,
           column.name + (is_nan ? ": expected a finite number, found '" : ": expected a number, found '") +
               std::string(cell.text) + "'");
    }
    if (!std::isfinite(*value)) {
      fail(line_number, cell.column,
           column.name + ": expected a finite number, found '" + std::string(cell.text) + "'");
    }
    return *value * column.scale;
  }

  double normal_force(const std::vector<Cell>& cells, std::size_t line_number, cl::TestType type) const {
    const std::size_t index = index_of(Role::normal_force);
    if (index == columns_.size()) {
      if (type == cl::TestType::shear) {
        fail(line_number, 1,
             "shear test '" + std::string(cells[index_of(Role::test_id)].text) +
                 "' needs the normal force it held, but the file has no normal_force_<unit> column");
      }
      return 0.0;
    }
    const auto& cell = cells[index];
    if (cell.text.empty()) {
      if (type == cl::TestType::shear) {
        fail(line_number, cell.column,
             columns_[index].name + ": empty cell; a shear test needs the normal force it held (0 if none)");
      }
      return 0.0;
    }
    const double value = number(cells, Role::normal_force, line_number);
    if (type != cl::TestType::shear && value != 0.0) {
      fail(line_number, cell.column,
           columns_[index].name + ": expected 0 for a " + std::string(cl::to_string(type)) +
               " test (the normal force is the loading itself), found '" + std::string(cell.text) + "'");
    }
    return value;
  }

  std::string source_;
  bool ends_with_newline_ = true;
  std::size_t header_line_ = 0;
  std::vector<Column> columns_;
  std::vector<UnknownColumn> unknown_;
  std::vector<MeasuredTest> dataset_tests_;  // std::vector: current_ is re-taken after each emplace_back
  MeasuredTest* current_ = nullptr;          // non-owning: the test being read
};

}  // namespace

Dataset parse_rod_csv(std::string_view text, const std::string& source_name) {
  const bool ends_with_newline = text.empty() || text.back() == '\n';
  Parser parser(source_name, ends_with_newline);
  // LineReader needs a non-empty range; an empty text is reported as an empty file below.
  if (text.empty()) return parser.finish(0);
  io::LineReader reader(source_name, text.data(), text.data() + text.size());
  // Read one line ahead so that the parser knows which line is the last one.
  std::optional<std::string> pending;
  std::size_t pending_number = 0;
  std::size_t last_line = 0;
  auto handle = [&](const std::string& line, std::size_t number, bool last) {
    if (blank_or_comment(line)) return;
    if (!parser.has_header()) {
      parser.header(line, number);
    } else {
      parser.row(line, number, last);
    }
  };
  while (const char* line = reader.next_line()) {
    const auto number = static_cast<std::size_t>(reader.get_file_line());
    if (pending) handle(*pending, pending_number, false);
    pending = std::string(line);
    pending_number = number;
    last_line = number;
  }
  if (pending) handle(*pending, pending_number, true);
  return parser.finish(last_line);
}

Dataset load_rod_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path.string(), 0, 0}, "cannot open the file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(SourceLocation{path.string(), 0, 0}, "read error");
  return parse_rod_csv(buffer.str(), path.string());
}

}  // namespace bondlab::calibration
