#pragma once
// The one CSV reader of bondlab. fast-cpp-csv-parser (libfccp, io::CSVReader) splits the records:
// RFC 4180 quoting (io::double_quote_escape), the columns by name (read_header: a header column
// that is not selected is skipped, an optional one may be absent), blank lines and lines that
// start with '#' skipped, \n and \r\n line ends, a UTF-8 byte-order mark. This layer adds what fccp
// does not do:
//  - the delimiter, chosen from the header: comma, semicolon or tab, the most frequent outside quotes;
//  - every error at file:line:column, the column counted in characters (UTF-8), and cell counts
//    against the header named ("expected 5 cells as in the header, found 6");
//  - bytes fccp misreads: a NUL byte is an error (fccp ends the cell there and drops the rest);
//    a lone \r (old Mac line end) ends the line, and a line break inside a quoted cell stays in the
//    cell (fccp knows only \n and ends the record there);
//  - strict quoting: a quote may only open a cell ("a"b and a"b are errors, fccp keeps them as text);
//  - numbers: units::parse_number, and a decimal comma in files whose delimiter is not a comma.
// What the columns mean (units, plausibility, metadata) is the business of each reader.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/common/input_error.hpp"

namespace bondlab::csv {

namespace detail {
struct TableState;
}

// The most columns one reader selects (fccp's io::CSVReader takes the count at compile time).
inline constexpr std::size_t kMaxSelectedColumns = 64;

struct HeaderCell {
  std::string name;        // trimmed, unquoted
  std::size_t column = 0;  // 1-based character column where the cell starts
};

struct Column {
  std::string name;       // as in the header
  bool optional = false;  // may be absent from the header
};

// One record: the cells of the selected columns, in the order of the selection. Valid until the
// table reads the next record.
class Row {
 public:
  Row() = default;
  Row(const Row&) = delete;  // the cells are views into the row's own storage
  Row& operator=(const Row&) = delete;
  Row(Row&&) noexcept = default;
  Row& operator=(Row&&) noexcept = default;

  [[nodiscard]] std::size_t line() const noexcept { return line_; }  // where the record starts
  [[nodiscard]] std::size_t size() const noexcept { return cells_.size(); }
  // False for an optional column the header does not have.
  [[nodiscard]] bool has(std::size_t k) const noexcept { return present_[k]; }
  // The cell, trimmed and unquoted; empty when !has(k).
  [[nodiscard]] std::string_view operator[](std::size_t k) const noexcept { return cells_[k]; }
  // Where the cell starts (the record's start when !has(k)).
  [[nodiscard]] SourceLocation at(std::size_t k) const;
  // Just past the record's last character.
  [[nodiscard]] SourceLocation end() const;
  [[noreturn]] void fail(std::size_t k, const std::string& message) const;
  // The cell as a number: plain, or with a decimal comma where the delimiter is not a comma.
  [[nodiscard]] std::optional<double> number(std::size_t k) const;

 private:
  friend class Table;
  const detail::TableState* table_ = nullptr;  // non-owning: the state of the table that read the row
  std::size_t record_ = 0;                     // index of the record's line in the table
  std::size_t line_ = 0;
  std::vector<std::string_view> cells_;
  std::vector<bool> present_;
  std::vector<std::string> restored_;  // cells whose line breaks were given back
};

class Table {
 public:
  // The text of a CSV file named `source` in messages. InputError for a NUL byte.
  Table(std::string text, std::string source);
  // Reads the file; InputError when it cannot be opened or read.
  [[nodiscard]] static Table read_file(const std::filesystem::path& path);
  Table(Table&&) noexcept;
  Table& operator=(Table&&) noexcept;
  ~Table();

  [[nodiscard]] const std::string& source() const noexcept;
  [[nodiscard]] char delimiter() const noexcept;
  // The header is the first line that is neither blank nor a comment; none in an empty file.
  [[nodiscard]] bool has_header() const noexcept;
  [[nodiscard]] std::size_t header_line() const noexcept;
  [[nodiscard]] const std::vector<HeaderCell>& header() const noexcept;
  // Just past the header's last character.
  [[nodiscard]] SourceLocation header_end() const;
  // Where a header cell starts.
  [[nodiscard]] SourceLocation header_at(const HeaderCell& cell) const;

  // The columns to read, by name (fccp's read_header); once, before the first next(). A required
  // column absent from the header is an InputError at the header's end; so is a column the header
  // has twice.
  void select(const std::vector<Column>& columns);
  // The next record (blank and comment lines skipped); false at the end. InputError for a record
  // whose cells do not match the header, a quote out of place, a quoted cell never closed.
  bool next(Row& row);

 private:
  std::unique_ptr<detail::TableState> state_;
};

// "1889,30" as 1889.3: exactly one comma and no point. nullopt when it is not such a number.
[[nodiscard]] std::optional<double> parse_decimal_comma(std::string_view text);

// "comma", "semicolon", "tab", for messages.
[[nodiscard]] std::string describe_delimiter(char delimiter);

}  // namespace bondlab::csv
