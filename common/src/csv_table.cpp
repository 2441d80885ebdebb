#include "bondlab/common/csv_table.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bondlab/common/units.hpp"

// fccp's asynchronous reader reads ahead in a thread of its own; the text is in memory already.
#define CSV_IO_NO_THREAD
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"  // fccp cuts file names to 255 bytes on purpose
#endif
#include <libfccp/csv.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace bondlab::csv {
namespace {

using Trim = io::trim_chars<' ', '\t'>;
using Comments = io::single_and_empty_line_comment<'#'>;
template <char Delimiter>
using Quotes = io::double_quote_escape<Delimiter, '"'>;
template <char Delimiter>
using FccpReader =
    io::CSVReader<kMaxSelectedColumns, Trim, Quotes<Delimiter>, io::throw_on_overflow, Comments>;

using Names = std::array<std::string, kMaxSelectedColumns>;
using Cells = std::array<char*, kMaxSelectedColumns>;

constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";

// fccp's CSVReader for the delimiter the header chose, behind one interface.
class RowSource {
 public:
  virtual ~RowSource() = default;
  virtual void read_header(const Names& names) = 0;
  virtual bool read_row(Cells& cells) = 0;
  [[nodiscard]] virtual unsigned line() const = 0;
};

template <char Delimiter>
class FccpRowSource final : public RowSource {
 public:
  FccpRowSource(const std::string& source, const std::string& text)
      : reader_(source, text.data(), text.data() + text.size()) {}
  void read_header(const Names& names) override {
    read_header(names, std::make_index_sequence<kMaxSelectedColumns>{});
  }
  bool read_row(Cells& cells) override {
    return read_row(cells, std::make_index_sequence<kMaxSelectedColumns>{});
  }
  [[nodiscard]] unsigned line() const override { return reader_.get_file_line(); }

 private:
  template <std::size_t... I>
  void read_header(const Names& names, std::index_sequence<I...>) {
    // Unselected header columns are skipped; a selected one may be absent (optional columns:
    // the required ones were checked against the header before).
    reader_.read_header(io::ignore_extra_column | io::ignore_missing_column, names[I]...);
  }
  template <std::size_t... I>
  bool read_row(Cells& cells, std::index_sequence<I...>) {
    return reader_.read_row(cells[I]...);
  }

  FccpReader<Delimiter> reader_;
};

bool is_continuation_byte(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// The bytes the pre-pass acts on: NUL, quote and line ends.
constexpr auto kSpecialBytes = [] {
  std::array<bool, 256> table{};
  for (const unsigned char c : {'\0', '"', '\r', '\n'}) table[c] = true;
  return table;
}();
bool is_special(char c) { return kSpecialBytes[static_cast<unsigned char>(c)]; }

}  // namespace

namespace detail {

// One line as fccp reads it: a line break inside quotes does not end it.
struct Line {
  std::size_t begin = 0, end = 0;  // byte offsets; `end` before the line end (\n, \r\n)
  std::size_t physical = 0;        // 1-based line of the file where it starts
  bool quotes = false;             // holds a '"'
  bool breaks = false;             // holds line breaks inside quotes (as placeholders)
  bool comment = false;            // blank or '#' (fccp's comment policy)
};

// A cell of the raw text: where it lies (trimmed, quotes included) and its content.
struct RawCell {
  std::size_t begin = 0, end = 0;
  std::string text;
};

struct TableState {
  std::string source;
  std::string text;  // normalised for fccp: lone \r as \n, line breaks inside quotes as placeholders
  std::vector<Line> lines;
  std::size_t header = 0;  // index into lines; lines.size() when there is none
  char delimiter = ',';
  std::vector<HeaderCell> header_cells;
  bool ends_with_line_break = true;
  std::optional<std::size_t> unclosed_quote;  // offset of a quote never closed
  // Line breaks inside quotes stand for themselves in the text fccp reads as two control bytes the
  // file does not hold; 0 until one is needed (a NUL byte is refused, so 0 matches nothing).
  char quoted_cr = 0, quoted_lf = 0;
  std::unique_ptr<RowSource> rows;
  std::vector<std::size_t> selected;  // header index of each selected column
  std::vector<bool> present;

  [[nodiscard]] std::size_t characters(std::size_t from, std::size_t to) const {
    std::size_t count = 0;
    for (std::size_t i = from; i < to; ++i) count += !is_continuation_byte(text[i]);
    return count;
  }

  // file:line:column of a byte offset inside line `index`.
  [[nodiscard]] SourceLocation locate(std::size_t index, std::size_t offset) const {
    const auto& line = lines[index];
    std::size_t physical = line.physical, column = 1;
    for (std::size_t i = line.begin; i < offset; ++i) {
      const char c = text[i];
      if (c == quoted_lf || (c == quoted_cr && (i + 1 >= text.size() || text[i + 1] != quoted_lf))) {
        ++physical;
        column = 1;
      } else if (c != quoted_cr && !is_continuation_byte(c)) {
        ++column;
      }
    }
    return {source, physical, column};
  }

  [[noreturn]] void fail(std::size_t index, std::size_t offset, const std::string& message) const {
    throw InputError(locate(index, offset), message);
  }

  [[nodiscard]] std::string restore_breaks(std::string text_with_placeholders) const {
    if (quoted_lf == 0) return text_with_placeholders;
    for (char& c : text_with_placeholders) {
      if (c == quoted_cr) c = '\r';
      if (c == quoted_lf) c = '\n';
    }
    return text_with_placeholders;
  }

  void choose_placeholders(std::size_t physical, std::size_t physical_start, std::size_t at);
  void normalise();
  void find_header();
  template <char Delimiter>
  [[nodiscard]] std::vector<RawCell> split_as(std::size_t index) const;
  [[nodiscard]] std::vector<RawCell> split(std::size_t index) const;
  void check_quoting(std::size_t index, const RawCell& cell) const;
  [[noreturn]] void cell_count_error(std::size_t index) const;
  [[noreturn]] void unclosed_quote_error(std::size_t index) const;
};

void TableState::choose_placeholders(std::size_t physical, std::size_t physical_start, std::size_t at) {
  std::array<bool, 256> used{};
  for (const char c : text) used[static_cast<unsigned char>(c)] = true;
  std::vector<char> unused;
  for (int c = 1; c < 0x20; ++c) {
    if (c != '\t' && c != '\n' && c != '\r' && !used[static_cast<std::size_t>(c)])
      unused.push_back(static_cast<char>(c));
  }
  if (unused.size() < 2) {
    throw InputError({source, physical, characters(physical_start, at) + 1},
                     "a line break inside a quoted cell cannot be read in a file that holds nearly every "
                     "control character");
  }
  quoted_cr = unused[0];
  quoted_lf = unused[1];
}

// The smallest pass that makes fccp read every dialect: a NUL byte is an error (fccp would end the
// cell there), a lone \r becomes \n (fccp splits lines at \n only), a line break inside quotes a
// placeholder (fccp would end the record there). Records the lines as fccp will count them.
void TableState::normalise() {
  std::size_t i = text.starts_with(kByteOrderMark) ? kByteOrderMark.size() : 0;  // fccp skips it too
  Line line{i, i, 1};
  std::size_t physical = 1, physical_start = i, open_quote = 0;
  bool quoted = false, line_start = true;
  const auto end_line = [&](std::size_t end) {
    line.end = end;
    // fccp's comment policy, asked only where the first character does not decide (a line of
    // blanks is a comment, one that starts with '#' was found at its start).
    const char first = line.end > line.begin ? text[line.begin] : '\0';
    if (!line.comment && (first == '\0' || first == ' ' || first == '\t')) {
      line.comment = Comments::is_comment(text.substr(line.begin, line.end - line.begin).c_str());
    }
    lines.push_back(line);
  };
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (std::exchange(line_start, false)) line.comment = c == '#';
    if (!is_special(c)) continue;  // most bytes: one test
    if (c == '\0') {
      throw InputError(
          {source, physical, characters(physical_start, i) + 1},
          "NUL byte inside a cell (the file is binary or corrupted; a cell must not contain \\0)");
    }
    if (c == '"' && !line.comment) {
      quoted = !quoted;
      line.quotes = true;
      if (quoted) open_quote = i;
      continue;
    }
    if (c != '\r' && c != '\n') continue;
    const bool cr_lf = c == '\r' && i + 1 < text.size() && text[i + 1] == '\n';
    if (quoted) {
      if (quoted_lf == 0) choose_placeholders(physical, physical_start, i);
      text[i] = c == '\r' ? quoted_cr : quoted_lf;
      line.breaks = true;
      if (!cr_lf) {
        ++physical;
        physical_start = i + 1;
      }
      continue;
    }
    if (cr_lf) continue;  // the \n ends the line; fccp drops the \r before it
    if (c == '\r') text[i] = '\n';
    end_line(i > line.begin && text[i - 1] == '\r' ? i - 1 : i);
    ++physical;
    physical_start = i + 1;
    line = Line{i + 1, i + 1, physical};
    line_start = true;
  }
  if (line.begin < text.size()) end_line(text.size());
  ends_with_line_break = lines.empty() || lines.back().end < text.size();
  if (quoted) unclosed_quote = open_quote;
}

template <char Delimiter>
std::vector<RawCell> TableState::split_as(std::size_t index) const {
  const auto& line = lines[index];
  std::string buffer = text.substr(line.begin, line.end - line.begin);
  char* const base = buffer.data();
  std::vector<RawCell> cells;
  for (char* cursor = base;;) {
    // fccp's own splitting (its quote and trim policies), on a copy that keeps the offsets.
    char* const cell_end = cursor + (Quotes<Delimiter>::find_next_column_end(cursor) - cursor);
    const bool last = *cell_end == '\0';
    char *begin = cursor, *end = cell_end;
    Trim::trim(begin, end);
    RawCell cell{line.begin + static_cast<std::size_t>(begin - base),
                 line.begin + static_cast<std::size_t>(end - base),
                 {}};
    Quotes<Delimiter>::unescape(begin, end);
    cell.text = restore_breaks(std::string(begin, end));
    cells.push_back(std::move(cell));
    if (last) break;
    cursor = cell_end + 1;
  }
  return cells;
}

std::vector<RawCell> TableState::split(std::size_t index) const {
  try {
    switch (delimiter) {
      case ';': return split_as<';'>(index);
      case '\t': return split_as<'\t'>(index);
      default: return split_as<','>(index);
    }
  } catch (const io::error::escaped_string_not_closed&) {
    unclosed_quote_error(index);
  }
}

// fccp opens a quote anywhere in a cell; RFC 4180 only at its start.
void TableState::unclosed_quote_error(std::size_t index) const {
  const std::size_t at = unclosed_quote.value_or(lines[index].begin);
  std::size_t before = at;
  while (before > lines[index].begin && (text[before - 1] == ' ' || text[before - 1] == '\t')) --before;
  if (before > lines[index].begin && text[before - 1] != delimiter && text[before - 1] != '"') {
    fail(index, at,
         "a quote inside a cell that does not start with one (quote the whole cell and write the quote "
         "as \"\")");
  }
  fail(index, at, "quoted cell is never closed (a \" without its closing \")");
}

// RFC 4180: a quote opens a cell or is doubled inside a quoted one. fccp keeps "a"b and a"b as text.
void TableState::check_quoting(std::size_t index, const RawCell& cell) const {
  const std::string_view raw(text.data() + cell.begin, cell.end - cell.begin);
  const auto quote = raw.find('"');
  if (quote == std::string_view::npos) return;
  if (quote != 0) {
    fail(index, cell.begin + quote,
         "a quote inside a cell that does not start with one (quote the whole cell and write the quote "
         "as \"\")");
  }
  std::size_t close = 1;
  for (;;) {
    close = raw.find('"', close);
    if (close == std::string_view::npos) return;  // never closed: fccp reports it
    if (close + 1 < raw.size() && raw[close + 1] == '"') {
      close += 2;
      continue;
    }
    break;
  }
  if (close + 1 == raw.size()) return;
  const auto after = raw.find_first_not_of(" \t", close + 1);
  fail(index, cell.begin + after,
       "unexpected text after the closing quote of a cell (a quote inside a quoted cell is written \"\")");
}

void TableState::find_header() {
  header = lines.size();
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (!lines[k].comment) {
      header = k;
      break;
    }
  }
  if (header == lines.size()) return;
  // The delimiter: the most frequent of comma, semicolon and tab outside quotes (comma on a tie).
  std::size_t commas = 0, semicolons = 0, tabs = 0;
  bool quoted = false;
  for (std::size_t i = lines[header].begin; i < lines[header].end; ++i) {
    const char c = text[i];
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    commas += c == ',';
    semicolons += c == ';';
    tabs += c == '\t';
  }
  delimiter = semicolons > commas && semicolons >= tabs ? ';'
              : tabs > commas && tabs > semicolons      ? '\t'
                                                        : ',';
  for (auto& cell : split(header)) {
    if (lines[header].quotes) check_quoting(header, cell);
    header_cells.push_back({std::move(cell.text), locate(header, cell.begin).column});
  }
}

void TableState::cell_count_error(std::size_t index) const {
  const auto cells = split(index);
  const std::size_t expected = header_cells.size();
  const std::string counts = "expected " + std::to_string(expected) + " cells as in the header, found " +
                             std::to_string(cells.size());
  if (cells.size() > expected) {
    fail(index, cells[expected].begin,
         counts +
             (delimiter == ',' ? " (a decimal comma? write 1.5, not 1,5, or quote the cell: \"1,5\")" : ""));
  }
  const bool truncated = index + 1 == lines.size() && !ends_with_line_break;
  fail(index, lines[index].end,
       truncated ? "truncated last line: " + counts + " (the file ends in the middle of a line)" : counts);
}

}  // namespace detail

// ---- Table -------------------------------------------------------------------------------------

Table::Table(std::string text, std::string source) : state_(std::make_unique<detail::TableState>()) {
  state_->source = std::move(source);
  state_->text = std::move(text);
  state_->normalise();
  state_->find_header();
}

Table Table::read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path.string(), 0, 0}, "cannot open the file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(SourceLocation{path.string(), 0, 0}, "read error");
  return Table(std::move(buffer).str(), path.string());
}

Table::Table(Table&&) noexcept = default;
Table& Table::operator=(Table&&) noexcept = default;
Table::~Table() = default;

const std::string& Table::source() const noexcept { return state_->source; }
char Table::delimiter() const noexcept { return state_->delimiter; }
bool Table::has_header() const noexcept { return state_->header < state_->lines.size(); }
std::size_t Table::header_line() const noexcept {
  return has_header() ? state_->lines[state_->header].physical : 0;
}
const std::vector<HeaderCell>& Table::header() const noexcept { return state_->header_cells; }

SourceLocation Table::header_end() const {
  if (!has_header()) return {state_->source, 1, 1};
  return state_->locate(state_->header, state_->lines[state_->header].end);
}

SourceLocation Table::header_at(const HeaderCell& cell) const {
  return {state_->source, header_line(), cell.column};
}

void Table::select(const std::vector<Column>& columns) {
  auto& s = *state_;
  if (!has_header() || s.rows) throw std::logic_error("csv::Table::select: no header, or called twice");
  const auto& header = s.header_cells;
  const auto header_index = [&](const std::string& name) {
    return static_cast<std::size_t>(
        std::find_if(header.begin(), header.end(), [&](const HeaderCell& c) { return c.name == name; }) -
        header.begin());
  };
  if (columns.size() > kMaxSelectedColumns) {
    const auto at = header_index(columns[kMaxSelectedColumns].name);
    throw InputError(at < header.size() ? header_at(header[at]) : header_end(),
                     "more than " + std::to_string(kMaxSelectedColumns) + " columns; bondlab reads at most " +
                         std::to_string(kMaxSelectedColumns));
  }
  Names names;
  names.fill(std::string(1, '\0'));  // matches no header cell: fccp finds it missing, which is allowed
  s.selected.clear();
  s.present.clear();
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const auto& column = columns[k];
    for (std::size_t j = 0; j < k; ++j) {
      if (columns[j].name == column.name)
        throw std::invalid_argument("csv::Table::select: column '" + column.name + "' selected twice");
    }
    const auto at = header_index(column.name);
    if (at == header.size() && !column.optional)
      throw InputError(header_end(), "missing column " + column.name);
    for (std::size_t j = at + 1; j < header.size(); ++j) {
      if (header[j].name == column.name) {
        throw InputError(header_at(header[j]), "column '" + column.name +
                                                   "' appears twice in the header (first at column " +
                                                   std::to_string(header[at].column) + ")");
      }
    }
    names[k] = column.name;
    s.selected.push_back(at);
    s.present.push_back(at < header.size());
  }
  switch (s.delimiter) {
    case ';': s.rows = std::make_unique<FccpRowSource<';'>>(s.source, s.text); break;
    case '\t': s.rows = std::make_unique<FccpRowSource<'\t'>>(s.source, s.text); break;
    default: s.rows = std::make_unique<FccpRowSource<','>>(s.source, s.text); break;
  }
  try {
    s.rows->read_header(names);
  } catch (const io::error::line_length_limit_exceeded&) {
    throw InputError(header_end(), "the header line is longer than 16 MiB");
  }
}

bool Table::next(Row& row) {
  auto& s = *state_;
  if (!s.rows) throw std::logic_error("csv::Table::next: select the columns first");
  Cells cells{};
  try {
    if (!s.rows->read_row(cells)) return false;
  } catch (const io::error::too_few_columns&) {
    s.cell_count_error(s.rows->line() - 1);
  } catch (const io::error::too_many_columns&) {
    s.cell_count_error(s.rows->line() - 1);
  } catch (const io::error::escaped_string_not_closed&) {
    s.unclosed_quote_error(s.rows->line() - 1);
  } catch (const io::error::line_length_limit_exceeded&) {
    const std::size_t index = s.rows->line() - 1;
    s.fail(index, s.lines[index].begin, "line longer than 16 MiB");
  }
  const std::size_t index = s.rows->line() - 1;
  const auto& line = s.lines[index];
  if (line.quotes) {
    for (const auto& cell : s.split(index)) s.check_quoting(index, cell);
  }
  row.table_ = &s;
  row.record_ = index;
  row.line_ = line.physical;
  row.cells_.assign(s.selected.size(), std::string_view{});
  row.present_ = s.present;
  row.restored_.clear();
  if (line.breaks) row.restored_.reserve(s.selected.size());  // no reallocation: cells_ views them
  for (std::size_t k = 0; k < s.selected.size(); ++k) {
    if (!s.present[k] || cells[k] == nullptr) continue;
    if (line.breaks) {
      row.cells_[k] = row.restored_.emplace_back(s.restore_breaks(cells[k]));
    } else {
      row.cells_[k] = cells[k];
    }
  }
  return true;
}

// ---- Row ---------------------------------------------------------------------------------------

SourceLocation Row::at(std::size_t k) const {
  const auto& s = *table_;
  if (!present_[k]) return s.locate(record_, s.lines[record_].begin);
  const auto cells = s.split(record_);
  return s.locate(record_, cells[s.selected[k]].begin);
}

SourceLocation Row::end() const { return table_->locate(record_, table_->lines[record_].end); }

void Row::fail(std::size_t k, const std::string& message) const { throw InputError(at(k), message); }

std::optional<double> Row::number(std::size_t k) const {
  if (auto value = units::parse_number(cells_[k])) return value;
  if (table_->delimiter != ',') return parse_decimal_comma(cells_[k]);
  return std::nullopt;
}

// ---- numbers and names -------------------------------------------------------------------------

std::optional<double> parse_decimal_comma(std::string_view text) {
  if (std::count(text.begin(), text.end(), ',') != 1 || text.find('.') != std::string_view::npos) {
    return std::nullopt;
  }
  std::string with_point(text);
  with_point[with_point.find(',')] = '.';
  return units::parse_number(with_point);
}

std::string describe_delimiter(char delimiter) {
  switch (delimiter) {
    case ',': return "comma";
    case ';': return "semicolon";
    case '\t': return "tab";
  }
  return std::string("'") + delimiter + "'";
}

}  // namespace bondlab::csv
