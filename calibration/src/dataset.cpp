#include "bondlab/calibration/dataset.hpp"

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

// The reader is our own, not a CSV library's line splitter: every error must name the character
// column of the bad cell, the header decides how many columns there are, and the dialects met in
// practice must be read or named: RFC 4180 quoting (delimiters, quotes and line breaks inside
// "..."), ';' or tab as the delimiter (spreadsheets in locales with a decimal comma), \n, \r\n or a
// lone \r as line end, a UTF-8 byte-order mark. A NUL byte is an error, never the end of a cell.

enum class Role { test_id, test_type, normal_force, displacement, force, specimen, metadata };

struct Column {
  std::string name;
  Role role = Role::metadata;
  double scale = 1.0;        // to SI, for numeric columns
  std::size_t position = 0;  // 1-based character column of the header cell
};

struct Cell {
  std::string text;        // trimmed, quotes removed
  std::size_t line = 0;    // 1-based line where the cell starts
  std::size_t column = 0;  // 1-based character column where the cell starts
};

struct Record {
  std::vector<Cell> cells;
  std::size_t line = 0;        // first line of the record
  std::size_t end_column = 0;  // 1-based column just past the record's last character
  bool last = false;           // nothing but blank lines follows
};

std::string_view trim_blanks(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

std::string describe_delimiter(char delimiter) {
  switch (delimiter) {
    case ',': return "comma";
    case ';': return "semicolon";
    case '\t': return "tab";
  }
  return std::string("'") + delimiter + "'";
}

class RecordReader {
 public:
  RecordReader(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {
    if (text_.starts_with("\xEF\xBB\xBF")) text_.remove_prefix(3);  // UTF-8 byte-order mark
  }

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& message) const {
    throw InputError(SourceLocation{source_, line, column}, message);
  }

  // The delimiter of the first record that is not blank or a comment: the most frequent of
  // comma, semicolon and tab outside quotes (comma on a tie or when there is none).
  [[nodiscard]] char detect_delimiter() const {
    std::size_t position = 0;
    while (position < text_.size()) {
      const std::size_t end = line_end(position);
      const auto line = trim_blanks(text_.substr(position, end - position));
      if (!line.empty() && line.front() != '#') {
        std::size_t commas = 0, semicolons = 0, tabs = 0;
        bool quoted = false;
        for (const char c : line) {
          if (c == '"') quoted = !quoted;
          if (quoted) continue;
          commas += c == ',';
          semicolons += c == ';';
          tabs += c == '\t';
        }
        if (semicolons > commas && semicolons >= tabs) return ';';
        if (tabs > commas && tabs > semicolons) return '\t';
        return ',';
      }
      position = skip_line_end(end);
    }
    return ',';
  }

  void set_delimiter(char delimiter) { delimiter_ = delimiter; }

  // The next record that is not blank and not a comment; false at the end of the text.
  bool next(Record& record) {
    for (;;) {
      if (position_ >= text_.size()) return false;
      const std::size_t end = line_end(position_);
      const auto line = text_.substr(position_, end - position_);
      const auto content = trim_blanks(line);
      if (content.empty() || content.front() == '#') {
        check_no_nul(line, 1);
        position_ = skip_line_end(end);
        ++line_;
        column_ = 1;
        continue;
      }
      break;
    }
    record = Record{};
    record.line = line_;
    for (;;) {
      Cell cell;
      const bool more = read_cell(cell);
      record.cells.push_back(std::move(cell));
      if (!more) break;
    }
    record.end_column = column_;
    // Past the line end (if any), then note whether only blank lines remain.
    if (position_ < text_.size()) {
      position_ = skip_line_end(position_);
      ++line_;
      column_ = 1;
    }
    record.last = text_.find_first_not_of(" \t\r\n", position_) == std::string_view::npos;
    return true;
  }

  // Whether the text ends with a line break (a last line without one may be truncated).
  [[nodiscard]] bool ends_with_newline() const {
    return text_.empty() || text_.back() == '\n' || text_.back() == '\r';
  }

 private:
  [[nodiscard]] std::size_t line_end(std::size_t from) const {
    const std::size_t end = text_.find_first_of("\r\n", from);
    return end == std::string_view::npos ? text_.size() : end;
  }
  // Past one line end: \r\n, \n or a lone \r.
  [[nodiscard]] std::size_t skip_line_end(std::size_t at) const {
    if (at < text_.size() && text_[at] == '\r') {
      ++at;
      if (at < text_.size() && text_[at] == '\n') ++at;
      return at;
    }
    if (at < text_.size() && text_[at] == '\n') ++at;
    return at;
  }
  void check_no_nul(std::string_view line, std::size_t first_column) const {
    if (const auto nul = line.find('\0'); nul != std::string_view::npos) nul_error(line_, first_column + nul);
  }
  [[noreturn]] void nul_error(std::size_t line, std::size_t column) const {
    fail(line, column,
         "NUL byte inside a cell (the file is binary or corrupted; a cell must not contain \\0)");
  }
  [[nodiscard]] bool at_line_end() const {
    return position_ >= text_.size() || text_[position_] == '\n' || text_[position_] == '\r';
  }
  [[nodiscard]] bool is_blank(char c) const { return c == ' ' || (c == '\t' && delimiter_ != '\t'); }

  // Reads one cell from position_; true when a delimiter follows (another cell of this record).
  bool read_cell(Cell& cell) {
    while (position_ < text_.size() && is_blank(text_[position_])) advance();
    cell.line = line_;
    cell.column = column_;
    if (position_ < text_.size() && text_[position_] == '"') {
      read_quoted(cell);
    } else {
      const std::size_t start = position_;
      while (!at_line_end() && text_[position_] != delimiter_) {
        if (text_[position_] == '\0') nul_error(line_, column_);
        advance();
      }
      cell.text = std::string(trim_blanks(text_.substr(start, position_ - start)));
    }
    if (!at_line_end() && text_[position_] == delimiter_) {
      advance();
      return true;
    }
    return false;
  }

  void read_quoted(Cell& cell) {
    const std::size_t open_line = line_, open_column = column_;
    advance();  // the opening quote
    for (;;) {
      if (position_ >= text_.size()) {
        fail(open_line, open_column, "quoted cell is never closed (a \" without its closing \")");
      }
      const char c = text_[position_];
      if (c == '\0') nul_error(line_, column_);
      if (c == '"') {
        if (position_ + 1 < text_.size() && text_[position_ + 1] == '"') {  // "" is one quote
          cell.text.push_back('"');
          advance();
          advance();
          continue;
        }
        advance();  // the closing quote
        break;
      }
      if (c == '\r' || c == '\n') {  // a line break inside quotes belongs to the cell
        const std::size_t next = skip_line_end(position_);
        cell.text.append(text_.substr(position_, next - position_));
        position_ = next;
        ++line_;
        column_ = 1;
        continue;
      }
      cell.text.push_back(c);
      advance();
    }
    while (position_ < text_.size() && is_blank(text_[position_])) advance();
    if (!at_line_end() && text_[position_] != delimiter_) {
      fail(
          line_, column_,
          "unexpected text after the closing quote of a cell (a quote inside a quoted cell is written \"\")");
    }
    cell.text = std::string(trim_blanks(cell.text));
  }

  void advance() {
    // Columns count characters, not bytes: continuation bytes of UTF-8 do not advance them.
    if ((static_cast<unsigned char>(text_[position_]) & 0xC0) != 0x80) ++column_;
    ++position_;
  }

  std::string_view text_;
  std::string source_;
  char delimiter_ = ',';
  std::size_t position_ = 0;
  std::size_t line_ = 1;
  std::size_t column_ = 1;
};

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// "1889,30" read with a decimal comma (files whose cells are separated by ';' or tabs).
std::optional<double> decimal_comma_number(std::string_view text) {
  if (std::count(text.begin(), text.end(), ',') != 1 || text.find('.') != std::string_view::npos) {
    return std::nullopt;
  }
  std::string with_point(text);
  with_point[with_point.find(',')] = '.';
  return units::parse_number(with_point);
}

// Plausible magnitudes of a bonded-contact (rod) test in SI: beyond them the values are wrong
// (a unit mix-up, a corrupted file), not a stronger rod. The paper's rods fail at 2-64 kN.
constexpr double kMaxForce = 1e8;            // [N] errors above (100 MN)
constexpr double kLargeForce = 1e6;          // [N] warnings above (1 MN)
constexpr double kMaxDisplacement = 1.0;     // [m] errors above
constexpr double kLargeDisplacement = 0.05;  // [m] warnings above (50 mm)

constexpr const char* kExpectedHeader = "test_id,test_type,normal_force_N,displacement_m,force_N";

class Parser {
 public:
  Parser(std::string source, bool ends_with_newline, char delimiter)
      : source_(std::move(source)), ends_with_newline_(ends_with_newline), delimiter_(delimiter) {}

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& message) const {
    throw InputError(SourceLocation{source_, line, column}, message);
  }
  [[noreturn]] void fail(const Cell& cell, const std::string& message) const {
    fail(cell.line, cell.column, message);
  }

  void header(const Record& record) {
    const std::size_t line_number = record.line;
    header_line_ = line_number;
    const auto& cells = record.cells;
    // A file that starts with data has no header: say so, instead of complaining about its "names".
    const auto is_known_name = [](std::string_view name) {
      return name == "test_id" || name == "test_type" || name == "specimen" || name.starts_with("force_") ||
             name.starts_with("displacement_") || name.starts_with("normal_force_");
    };
    if (std::none_of(cells.begin(), cells.end(), [&](const Cell& c) { return is_known_name(c.text); })) {
      for (const auto& cell : cells) {
        if (units::parse_number(cell.text) || decimal_comma_number(cell.text)) {
          fail(cell, "no header: line " + std::to_string(line_number) + " holds data ('" + cell.text +
                         "' is a number); the first line must name the columns, e.g. " + kExpectedHeader);
        }
      }
    }
    for (const auto& cell : cells) {
      Column column{std::string(cell.text), Role::metadata, 1.0, cell.column};
      const std::string_view name = cell.text;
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
                 with_unit("force_", Role::force, units::Dimension::force)) {
      } else {
        column.role = Role::metadata;
        // rate_<unit> is part of the contract as metadata; anything else is kept but reported.
        if (!name.starts_with("rate_")) unknown_.push_back({std::string(name), cell.column});
      }
      for (const auto& previous : columns_) {
        if (previous.name == column.name || (previous.role == column.role && column.role != Role::metadata &&
                                             column.role != Role::specimen)) {
          fail(cell, "column '" + column.name + "' duplicates column '" + previous.name + "' at column " +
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
        fail(line_number, record.end_column,
             std::string("missing column ") + label + "; expected a header like " + kExpectedHeader +
                 (cells.size() == 1 ? " (the header has a single column: cells are separated by commas, "
                                      "semicolons or tabs)"
                                    : " (cells separated by " + describe_delimiter(delimiter_) + ")"));
      }
    }
  }

  void row(const Record& record) {
    const auto& cells = record.cells;
    const std::size_t line_number = record.line;
    if (cells.size() < columns_.size()) {
      const bool truncated = record.last && !ends_with_newline_;
      fail(line_number, record.end_column,
           (truncated ? "truncated last line: " : "") + std::string("expected ") +
               std::to_string(columns_.size()) + " cells as in the header, found " +
               std::to_string(cells.size()) + (truncated ? " (the file ends in the middle of a line)" : ""));
    }
    if (cells.size() > columns_.size()) {
      fail(cells[columns_.size()],
           "expected " + std::to_string(columns_.size()) + " cells as in the header, found " +
               std::to_string(cells.size()) +
               (delimiter_ == ',' ? " (a decimal comma? write 1.5, not 1,5, or quote the cell: \"1,5\")"
                                  : ""));
    }
    const auto& id_cell = cells[index_of(Role::test_id)];
    if (id_cell.text.empty()) fail(id_cell, "test_id: empty cell; expected a test name");
    const auto& type_cell = cells[index_of(Role::test_type)];

    if (current_ == nullptr || current_->id() != id_cell.text) {
      for (const auto& test : dataset_tests_) {
        if (test.id() == id_cell.text) {
          fail(id_cell, "test '" + std::string(id_cell.text) + "' already ended at line " +
                            std::to_string(test.lines.back()) +
                            "; the samples of a test must be consecutive rows");
        }
      }
      const auto type = cl::parse_test_type(type_cell.text);
      if (!type) {
        fail(type_cell, "test_type: expected tension, compression or shear, found '" +
                            std::string(type_cell.text) + "'");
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
        fail(type_cell, "test '" + current_->id() + "' is a " + std::string(cl::to_string(current_->type())) +
                            " test (line " + std::to_string(current_->lines.front()) +
                            ") but this row says '" + std::string(type_cell.text) +
                            "'; one test_id must keep one test type");
      }
      const double f_n = normal_force(cells, line_number, *type);
      if (f_n != current_->normal_force()) {
        const auto& cell = cells[index_of(Role::normal_force)];
        fail(cell, "normal force of test '" + current_->id() + "' changes within the test (" +
                       format_number(current_->normal_force()) + " N before, " + format_number(f_n) +
                       " N here); expected one held normal force per test");
      }
    }
    const double u = number(cells, Role::displacement, line_number);
    const double f = number(cells, Role::force, line_number);
    const auto& u_cell = cells[index_of(Role::displacement)];
    if (u < 0.0) {
      fail(u_cell, columns_[index_of(Role::displacement)].name +
                       ": expected a displacement >= 0 (a magnitude along the "
                       "loading direction), found '" +
                       std::string(u_cell.text) + "'");
    }
    auto& curve = current_->curve;
    if (!curve.displacement.empty() && u < curve.displacement.back()) {
      fail(u_cell, columns_[index_of(Role::displacement)].name + ": displacement runs backwards (" +
                       std::string(u_cell.text) + " after a larger value at line " +
                       std::to_string(current_->lines.back()) +
                       "); samples of a test must be in loading order");
    }
    const auto& f_cell = cells[index_of(Role::force)];
    if (std::fabs(f) > kMaxForce) {
      fail(f_cell, columns_[index_of(Role::force)].name + ": " + format_number(f) +
                       " N is not a plausible force for a bonded-contact test (at most " +
                       format_number(kMaxForce) + " N); check the column's unit");
    }
    if (u > kMaxDisplacement) {
      fail(u_cell, columns_[index_of(Role::displacement)].name + ": " + format_number(u) +
                       " m is not a plausible displacement for a bonded-contact test (at most " +
                       format_number(kMaxDisplacement) + " m); check the column's unit");
    }
    largest_force_ = std::max(largest_force_, std::fabs(f));
    largest_displacement_ = std::max(largest_displacement_, u);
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
      // A test whose force or displacement never changes carries nothing to fit: a law "calibrated"
      // on it would be made of its starting values.
      const auto& c = test.curve;
      if (std::all_of(c.force.begin(), c.force.end(), [](double f) { return f == 0.0; })) {
        fail(test.lines.front(), columns_[index_of(Role::force)].position,
             "test '" + test.id() + "': every force is 0 (" + std::to_string(test.size()) +
                 " samples); a test without force carries no information (wrong column?)");
      }
      if (c.displacement.front() == c.displacement.back()) {
        fail(test.lines.front(), columns_[index_of(Role::displacement)].position,
             "test '" + test.id() + "': the displacement never changes (" +
                 format_number(c.displacement.front()) + " m in all " + std::to_string(test.size()) +
                 " samples); the test carries no information");
      }
    }
    Dataset dataset;
    dataset.source = source_;
    dataset.tests = std::move(dataset_tests_);
    dataset.unknown_columns = std::move(unknown_);
    dataset.warnings = unit_warnings();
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

  double number(const std::vector<Cell>& cells, Role role, std::size_t /*line_number*/) const {
    const std::size_t index = index_of(role);
    const auto& cell = cells[index];
    const auto& column = columns_[index];
    if (cell.text.empty()) fail(cell, column.name + ": empty cell; expected a number");
    auto value = units::parse_number(cell.text);
    if (!value && delimiter_ != ',') value = decimal_comma_number(cell.text);
    if (!value) {
      const bool is_nan = cell.text.find("nan") != std::string_view::npos ||
                          cell.text.find("NaN") != std::string_view::npos ||
                          cell.text.find("NAN") != std::string_view::npos;
      fail(cell, column.name +
                     (is_nan ? ": expected a finite number, found '" : ": expected a number, found '") +
                     std::string(cell.text) + "'");
    }
    if (!std::isfinite(*value)) {
      fail(cell, column.name + ": expected a finite number, found '" + std::string(cell.text) + "'");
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
        fail(cell,
             columns_[index].name + ": empty cell; a shear test needs the normal force it held (0 if none)");
      }
      return 0.0;
    }
    const double value = number(cells, Role::normal_force, line_number);
    if (std::fabs(value) > kMaxForce) {
      fail(cell, columns_[index].name + ": " + format_number(value) +
                     " N is not a plausible normal force for a bonded-contact test (at most " +
                     format_number(kMaxForce) + " N); check the column's unit");
    }
    if (type != cl::TestType::shear && value != 0.0) {
      fail(cell, columns_[index].name + ": expected 0 for a " + std::string(cl::to_string(type)) +
                     " test (the normal force is the loading itself), found '" + std::string(cell.text) +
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

  std::string source_;
  bool ends_with_newline_ = true;
  char delimiter_ = ',';
  double largest_force_ = 0.0;         // [N], |force| over all samples
  double largest_displacement_ = 0.0;  // [m]
  std::size_t header_line_ = 0;
  std::vector<Column> columns_;
  std::vector<UnknownColumn> unknown_;
  std::vector<MeasuredTest> dataset_tests_;  // std::vector: current_ is re-taken after each emplace_back
  MeasuredTest* current_ = nullptr;          // non-owning: the test being read
};

}  // namespace

Dataset parse_rod_csv(std::string_view text, const std::string& source_name) {
  RecordReader reader(text, source_name);
  const char delimiter = reader.detect_delimiter();
  reader.set_delimiter(delimiter);
  Parser parser(source_name, reader.ends_with_newline(), delimiter);
  Record record;
  std::size_t last_line = 0;
  while (reader.next(record)) {
    last_line = record.line;
    if (!parser.has_header()) {
      parser.header(record);
    } else {
      parser.row(record);
    }
  }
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
