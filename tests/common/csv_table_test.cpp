// The CSV layer over fast-cpp-csv-parser: the dialects it reads (delimiters, RFC 4180 quoting, decimal
// commas, byte-order mark, CR and CRLF line ends, line breaks inside quotes) and the errors it gives,
// each at file:line:column counted in characters.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bondlab/common/csv_table.hpp"
#include "bondlab/common/input_error.hpp"

namespace {

using bondlab::InputError;
using bondlab::csv::Column;
using bondlab::csv::Row;
using bondlab::csv::Table;

struct Record {
  std::size_t line = 0;
  std::vector<std::string> cells;
};

// Every record of `text`, reading the named columns.
std::vector<Record> read_all(const std::string& text, const std::vector<Column>& columns) {
  Table table(text, "t.csv");
  table.select(columns);
  std::vector<Record> records;
  Row row;
  while (table.next(row)) {
    Record record{row.line(), {}};
    for (std::size_t k = 0; k < row.size(); ++k) record.cells.emplace_back(row[k]);
    records.push_back(std::move(record));
  }
  return records;
}

const std::vector<Column> kAb{{"a"}, {"b"}};

// The InputError `action` throws: its line, column and message.
template <class Action>
InputError error_of(Action action) {
  try {
    action();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("none");
}

void expect_error(const std::string& text, std::size_t line, std::size_t column, const std::string& message,
                  const std::vector<Column>& columns = kAb) {
  const auto error = error_of([&] { (void)read_all(text, columns); });
  EXPECT_EQ(error.where().file, "t.csv") << text;
  EXPECT_EQ(error.where().line, line) << error.what();
  EXPECT_EQ(error.where().column, column) << error.what();
  EXPECT_NE(std::string(error.what()).find(message), std::string::npos) << error.what();
}

TEST(CsvTable, ChoosesTheDelimiterFromTheHeader) {
  for (const char delimiter : {',', ';', '\t'}) {
    const std::string d(1, delimiter);
    const std::string text = "a" + d + "b\n1" + d + "2\n3" + d + "4\n";
    Table table(text, "t.csv");
    EXPECT_EQ(table.delimiter(), delimiter);
    const auto records = read_all(text, kAb);
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records[1].cells, (std::vector<std::string>{"3", "4"}));
    EXPECT_EQ(records[1].line, 3u);
  }
  // The most frequent outside quotes; a comma on a tie.
  EXPECT_EQ(Table("\"a;b;c\",d\n", "t.csv").delimiter(), ',');
  EXPECT_EQ(Table("a;b,c;d\n", "t.csv").delimiter(), ';');
  EXPECT_EQ(Table("a;b,c\n", "t.csv").delimiter(), ',');
  EXPECT_EQ(Table("single\n", "t.csv").delimiter(), ',');
}

TEST(CsvTable, HeaderCellsWithTheirCharacterColumns) {
  // A byte-order mark is not a character of the header; 'é' is one character of two bytes.
  Table table("\xEF\xBB\xBF# comment\n\n  t\xC3\xA9st , \"b,c\",d\n", "t.csv");
  ASSERT_TRUE(table.has_header());
  EXPECT_EQ(table.header_line(), 3u);
  ASSERT_EQ(table.header().size(), 3u);
  EXPECT_EQ(table.header()[0].name, "t\xC3\xA9st");
  EXPECT_EQ(table.header()[0].column, 3u);
  EXPECT_EQ(table.header()[1].name, "b,c");
  EXPECT_EQ(table.header()[1].column, 10u);
  EXPECT_EQ(table.header()[2].column, 16u);
  EXPECT_EQ(table.header_end().line, 3u);
  EXPECT_EQ(table.header_end().column, 17u);
  EXPECT_FALSE(Table("", "t.csv").has_header());
  EXPECT_FALSE(Table("\xEF\xBB\xBF\n# only a comment\n   \n", "t.csv").has_header());
}

TEST(CsvTable, ReadsRfc4180Quoting) {
  const auto records = read_all("a,b\n\"x, \"\"y\"\"\",\"\"\n  \"q\"  ,2\n", kAb);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].cells, (std::vector<std::string>{"x, \"y\"", ""}));
  EXPECT_EQ(records[1].cells, (std::vector<std::string>{"q", "2"}));
}

TEST(CsvTable, KeepsLineBreaksInsideQuotesAndCountsTheirLines) {
  const std::string text = "a,b\n\"two\nlines\",1\n\"cr\r\nlf\",2\n\"lone\rcr\",3\nlast,4\nbad,\"x\"y\n";
  Table table(text, "t.csv");
  table.select(kAb);
  Row row;
  ASSERT_TRUE(table.next(row));
  EXPECT_EQ(row[0], "two\nlines");
  EXPECT_EQ(row.line(), 2u);
  EXPECT_EQ(row.at(1).line, 3u);  // the cell after the break: line 3, column 8
  EXPECT_EQ(row.at(1).column, 8u);
  ASSERT_TRUE(table.next(row));
  EXPECT_EQ(row[0], "cr\r\nlf");
  EXPECT_EQ(row.line(), 4u);
  ASSERT_TRUE(table.next(row));
  EXPECT_EQ(row[0], "lone\rcr");
  EXPECT_EQ(row.line(), 6u);
  ASSERT_TRUE(table.next(row));
  EXPECT_EQ(row.line(), 8u);
  EXPECT_EQ(row[1], "4");
  const auto error = error_of([&] { (void)table.next(row); });
  EXPECT_EQ(error.where().line, 9u);
  EXPECT_EQ(error.where().column, 8u);
  EXPECT_NE(std::string(error.what()).find("unexpected text after the closing quote"), std::string::npos);
}

TEST(CsvTable, LineBreaksInsideQuotesSurviveControlCharactersInTheFile) {
  // The placeholders for quoted line breaks are bytes the file does not hold.
  const std::string text = "a,b\n\x01\x02,\"x\ny\"\n\x03,z\n";
  const auto records = read_all(text, kAb);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].cells, (std::vector<std::string>{"\x01\x02", "x\ny"}));
  EXPECT_EQ(records[1].cells, (std::vector<std::string>{"\x03", "z"}));
  EXPECT_EQ(records[1].line, 4u);
}

TEST(CsvTable, ReadsCrCrlfAndLfLineEndsAlike) {
  for (const std::string end : {"\n", "\r\n", "\r"}) {
    const std::string text = "a,b" + end + "1,2" + end + end + "# note" + end + "3,4" + end;
    const auto records = read_all(text, kAb);
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records[0].cells, (std::vector<std::string>{"1", "2"}));
    EXPECT_EQ(records[1].cells, (std::vector<std::string>{"3", "4"}));
    EXPECT_EQ(records[1].line, 5u);
  }
  // No line end after the last line: still a complete record.
  EXPECT_EQ(read_all("a,b\n1,2", kAb).at(0).cells[1], "2");
}

TEST(CsvTable, ReadsDecimalCommasWhereTheDelimiterIsNotAComma) {
  Table semicolons("a;b\n80,5;1e-6\n", "t.csv");
  semicolons.select(kAb);
  Row row;
  ASSERT_TRUE(semicolons.next(row));
  EXPECT_EQ(row.number(0), 80.5);
  EXPECT_EQ(row.number(1), 1e-6);
  Table commas("a,b\n\"80,5\",1.5\n", "t.csv");
  commas.select(kAb);
  ASSERT_TRUE(commas.next(row));
  EXPECT_FALSE(row.number(0)) << "a decimal comma in a comma-delimited file is ambiguous";
  EXPECT_EQ(row.number(1), 1.5);
  EXPECT_EQ(bondlab::csv::parse_decimal_comma("1889,30"), 1889.3);
  EXPECT_FALSE(bondlab::csv::parse_decimal_comma("1,889.30"));
  EXPECT_FALSE(bondlab::csv::parse_decimal_comma("1,2,3"));
}

TEST(CsvTable, SelectsColumnsByNameInAnyOrderAndSkipsTheOthers) {
  const std::string text = "c,b,a\n1,2,3\n4,5,6\n";
  const auto records = read_all(text, {{"a"}, {"b"}, {"extra", true}});
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].cells, (std::vector<std::string>{"6", "5", ""}));
  Table table(text, "t.csv");
  table.select({{"a"}, {"extra", true}});
  Row row;
  ASSERT_TRUE(table.next(row));
  EXPECT_TRUE(row.has(0));
  EXPECT_FALSE(row.has(1));
  EXPECT_EQ(row.at(0).column, 5u);
  EXPECT_EQ(row.end().column, 6u);
}

TEST(CsvTable, NamesTheColumnsTheHeaderLacksOrRepeats) {
  expect_error("a,c\n1,2\n", 1, 4, "missing column b");
  expect_error("a,b,a\n1,2,3\n", 1, 5, "column 'a' appears twice in the header (first at column 1)");
}

TEST(CsvTable, CountsTheCellsOfEachRecordAgainstTheHeader) {
  expect_error("a,b\n1,2\n1,2,3\n", 3, 5, "expected 2 cells as in the header, found 3 (a decimal comma?");
  expect_error("a;b\n1;2;3\n", 2, 5, "expected 2 cells as in the header, found 3");
  expect_error("a,b\n1,2\n1\n3,4\n", 3, 2, "expected 2 cells as in the header, found 1");
  expect_error("a,b\n1,2\n1", 3, 2, "truncated last line: expected 2 cells as in the header, found 1");
  // An unselected column still counts.
  expect_error("a,b,c\n1,2\n", 2, 4, "expected 3 cells as in the header, found 2");
}

TEST(CsvTable, RefusesQuotesOutOfPlace) {
  expect_error("a,b\n1,2\n\"3,4\n5,6\n", 3, 1, "quoted cell is never closed");
  expect_error("a,b\n1,\"x\" y\n", 2, 7, "unexpected text after the closing quote of a cell");
  expect_error("a,b\n1,3/4\"\n", 2, 6, "a quote inside a cell that does not start with one");
  expect_error("a,\"b\n", 1, 3, "quoted cell is never closed");
}

TEST(CsvTable, RefusesNulBytesWhereTheyAre) {
  const std::string text = std::string("a,b\n1,2\n\xC3\xA9,1") + '\0' + "9\n";
  const auto error = error_of([&] { (void)Table(text, "t.csv"); });
  EXPECT_EQ(error.where().line, 3u);
  EXPECT_EQ(error.where().column, 4u);  // é, comma, 1, then the NUL
  EXPECT_NE(std::string(error.what()).find("NUL byte inside a cell"), std::string::npos);
}

TEST(CsvTable, ReadsPastTheReadersBlocks) {
  // fccp reads in blocks of 16 MiB: a file over twice that is read in several.
  const std::string cell(1000, 'x');
  std::string text = "a,b\n";
  const std::size_t rows = 34'000;  // 34 MB
  for (std::size_t k = 0; k < rows; ++k) text += std::to_string(k) + "," + cell + "\n";
  ASSERT_GT(text.size(), std::size_t{32} << 20);
  Table table(std::move(text), "big.csv");
  table.select(kAb);
  Row row;
  std::size_t count = 0;
  bool intact = true;
  while (table.next(row)) {
    intact = intact && row[0] == std::to_string(count) && row[1] == cell && row.line() == count + 2;
    ++count;
  }
  EXPECT_EQ(count, rows);
  EXPECT_TRUE(intact);
}

TEST(CsvTable, NamesALineTooLongForTheReader) {
  const std::string text = "a,b\n1,2\n" + std::string((std::size_t{16} << 20) + 10, 'x') + ",2\n";
  expect_error(text, 3, 1, "line longer than 16 MiB");
}

TEST(CsvTable, ReadFileNamesAFileThatCannotBeOpened) {
  const auto error = error_of([] { (void)Table::read_file("/nonexistent/t.csv"); });
  EXPECT_EQ(error.where().file, "/nonexistent/t.csv");
  EXPECT_NE(std::string(error.what()).find("cannot open"), std::string::npos);
}

}  // namespace
