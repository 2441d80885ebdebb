// The rod CSV loader: good files (units, replicates, metadata) and the corpus of malformed files,
// each of which must be rejected with file:line:column and what was expected.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/common/input_error.hpp"

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;

namespace {

const std::filesystem::path kCorpus =
    std::filesystem::path(BONDLAB_SOURCE_DIR) / "tests/calibration/bad_inputs";

struct BadInput {
  const char* file;
  std::size_t line;
  std::size_t column;
  const char* expected;  // part of the message
};

class CalibrationBadInput : public testing::TestWithParam<BadInput> {};

TEST_P(CalibrationBadInput, IsRejectedWithLocation) {
  const auto& bad = GetParam();
  const auto path = kCorpus / bad.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    (void)cal::load_rod_csv(path);
    FAIL() << bad.file << " was accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(error.where().file, path.string());
    EXPECT_EQ(error.where().line, bad.line) << error.what();
    EXPECT_EQ(error.where().column, bad.column) << error.what();
    EXPECT_NE(std::string(error.what()).find(bad.expected), std::string::npos) << error.what();
    const std::string prefix =
        path.string() + ":" + std::to_string(bad.line) + ":" + std::to_string(bad.column) + ": ";
    EXPECT_EQ(std::string(error.what()).rfind(prefix, 0), 0u) << error.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, CalibrationBadInput,
    testing::Values(
        BadInput{"missing_column.csv", 1, 48, "missing column force_<unit>"},
        BadInput{"non_numeric.csv", 3, 19, "force_N: expected a number, found 'abc'"},
        BadInput{"nan.csv", 4, 19, "expected a finite number, found 'nan'"},
        BadInput{"inf.csv", 3, 14, "expected a finite number, found 'inf'"},
        BadInput{"empty.csv", 1, 1, "empty file"},
        BadInput{"header_only.csv", 2, 1, "no samples after the header"},
        BadInput{"few_samples.csv", 5, 1, "test 'C1' has 2 samples; expected at least 3"},
        BadInput{"unknown_type.csv", 2, 4,
                 "expected tension, compression, shear, torsion or shear_torsion, found 'bending'"},
        BadInput{"backwards.csv", 4, 14, "displacement runs backwards"},
        BadInput{"shear_no_normal_force.csv", 2, 10, "a shear test needs the normal force"},
        BadInput{"shear_without_normal_force_column.csv", 2, 1, "no normal_force_<unit> column"},
        BadInput{"two_types.csv", 4, 4, "one test_id must keep one test type"},
        BadInput{"truncated.csv", 5, 16, "truncated last line"},
        BadInput{"bad_unit.csv", 1, 49, "unknown force unit 'lbf'"},
        BadInput{"non_contiguous.csv", 8, 1, "must be consecutive rows"},
        BadInput{"normal_force_changes.csv", 4, 10, "changes within the test (2000 N before, 4000 N here)"},
        BadInput{"negative_displacement.csv", 2, 14, "expected a displacement >= 0"},
        BadInput{"extra_cells.csv", 3, 22, "expected 5 cells as in the header, found 6"},
        BadInput{"empty_test_id.csv", 3, 1, "test_id: empty cell"},
        BadInput{"nul_byte.csv", 3, 21, "NUL byte inside a cell"},
        BadInput{"no_header.csv", 1, 12, "no header: line 1 holds data ('0' is a number)"},
        BadInput{"all_zero_force.csv", 2, 49, "test 'T1': every force is 0"},
        BadInput{"implausible_force.csv", 3, 19, "force_N: 1e+300 N is not a plausible force"},
        BadInput{"unclosed_quote.csv", 3, 1, "quoted cell is never closed"},
        BadInput{"constant_displacement.csv", 2, 34, "the displacement never changes"},
        // Rotation tests (torsion, shear_torsion) and their columns rotation_<unit>, moment_<unit>.
        BadInput{"torsion_without_rotation_columns.csv", 5, 4,
                 "torsion tests are rotation tests, which need the columns rotation_<unit>"},
        BadInput{"moment_without_rotation.csv", 1, 57,
                 "column 'moment_Nm' needs a rotation column beside it"},
        BadInput{"rotation_without_moment.csv", 1, 57,
                 "column 'rotation_rad' needs a moment column beside it"},
        BadInput{"rotation_nan.csv", 3, 21, "rotation_rad: expected a finite number, found 'nan'"},
        BadInput{"moment_inf.csv", 4, 27, "moment_Nm: expected a finite number, found 'inf'"},
        BadInput{"rotation_backwards.csv", 4, 34, "rotation_rad: rotation runs backwards"},
        BadInput{"torsion_zero_moment.csv", 2, 70, "test 'R1': every moment is 0"}),
    [](const testing::TestParamInfo<BadInput>& param_info) {
      std::string name = param_info.param.file;
      name = name.substr(0, name.find('.'));
      for (char& c : name) {
        if (c == '-') c = '_';
      }
      return name;
    });

TEST(CalibrationLoader, EveryCorpusFileIsListed) {
  // A file added to the corpus without an expectation would silently go untested.
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kCorpus))
    count += entry.path().extension() == ".csv";
  EXPECT_EQ(count, 32u);
}

TEST(CalibrationLoader, ConvertsUnitsAndKeepsReplicatesApart) {
  const std::string text =
      "# two replicates of one shear condition, in kN and mm\r\n"
      "test_id,test_type,normal_force_kN,displacement_mm,force_kN,specimen,rate_m_per_s,operator\r\n"
      "S1,shear,2,0,0,rod-1,1.7e-6,ab\r\n"
      "S1,shear,2,0.01,0.6,rod-1,1.7e-6,ab\r\n"
      "\r\n"
      "S1,shear,2,0.02,1.2,rod-1,1.7e-6,ab\r\n"
      "S2,shear,2,0,0,rod-2,1.7e-6,cd\r\n"
      "S2,shear,2,10e-3,0.59,rod-2,1.7e-6,cd\r\n"
      "S2,shear,2,20e-3,1.19,rod-2,1.7e-6,cd\r\n"
      "T1,tension,0,0,0,rod-3,1.7e-6,cd\n"
      "T1,tension,,0.001,0.08,rod-3,1.7e-6,cd\n"
      "T1,tension,0,0.002,0.16,rod-3,1.7e-6,cd";  // no final newline: still a complete line
  const auto data = cal::parse_rod_csv(text, "inline.csv");
  ASSERT_EQ(data.tests.size(), 3u);
  EXPECT_EQ(data.sample_count(), 9u);
  const auto& s1 = data.tests[0];
  const auto& s2 = data.tests[1];
  EXPECT_EQ(s1.id(), "S1");
  EXPECT_EQ(s2.id(), "S2");
  EXPECT_EQ(s1.type(), cl::TestType::shear);
  EXPECT_DOUBLE_EQ(s1.normal_force(), 2000.0);
  EXPECT_DOUBLE_EQ(s2.normal_force(), 2000.0);
  EXPECT_DOUBLE_EQ(s1.curve.displacement[1], 1e-5);
  EXPECT_DOUBLE_EQ(s1.curve.force[2], 1200.0);
  EXPECT_EQ(s1.specimen, "rod-1");
  EXPECT_EQ(s2.metadata.at("operator"), "cd");
  EXPECT_EQ(s1.metadata.at("rate_m_per_s"), "1.7e-6");
  EXPECT_EQ((std::vector<std::size_t>{3, 4, 6}), s1.lines);
  EXPECT_EQ(data.find("T1"), 2u);
  EXPECT_EQ(data.tests[2].normal_force(), 0.0);
  // Only `operator` is unknown: specimen and rate_* are part of the contract.
  ASSERT_EQ(data.unknown_columns.size(), 1u);
  EXPECT_EQ(data.unknown_columns[0].name, "operator");
  EXPECT_EQ(data.unknown_columns[0].column, 82u);
}

// Rotation tests: the optional columns in their units, one view per measured channel (a torsion
// test its moment, a shear_torsion test its shear force and its moment), each with the whole path.
// Values read through a unit conversion, to the last few bits (EXPECT_DOUBLE_EQ).
void expect_values(const std::vector<double>& actual, const std::vector<double>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < actual.size(); ++i) EXPECT_DOUBLE_EQ(actual[i], expected[i]) << "sample " << i;
}

TEST(CalibrationLoader, ReadsRotationTestsAsViewsOfTheirChannels) {
  const std::string text =
      "test_id,test_type,normal_force_kN,displacement_mm,force_kN,rotation_mrad,moment_kNm\n"
      "T1,tension,0,0,0,,\n"
      "T1,tension,0,0.001,0.08,0,0\n"
      "T1,tension,0,0.002,0.16,,\n"
      "R1,torsion,4,0,0,0,0\n"
      "R1,torsion,4,0,0,1,0.002\n"
      "R1,torsion,4,0,0,2,0.004\n"
      "ST1,shear_torsion,2,0,0,0,0\n"
      "ST1,shear_torsion,2,0.01,0.6,0.5,0.001\n"
      "ST1,shear_torsion,2,0.02,1.2,1,0.002\n";
  const auto data = cal::parse_rod_csv(text, "rotation.csv");
  ASSERT_EQ(data.tests.size(), 4u);
  const auto& r1 = data.tests[1];
  EXPECT_EQ(r1.id(), "R1");
  EXPECT_EQ(r1.type(), cl::TestType::torsion);
  EXPECT_TRUE(r1.is_moment());
  EXPECT_DOUBLE_EQ(r1.normal_force(), 4000.0);
  expect_values(r1.curve.displacement, {0.0, 1e-3, 2e-3});  // rotation [rad]
  expect_values(r1.curve.force, {0.0, 2.0, 4.0});           // moment [N*m]
  expect_values(r1.rotation.slip, {0.0, 0.0, 0.0});
  const auto& st_force = data.tests[2];
  const auto& st_moment = data.tests[3];
  EXPECT_EQ(st_force.id(), "ST1");
  EXPECT_FALSE(st_force.is_moment());
  expect_values(st_force.curve.displacement, {0.0, 1e-5, 2e-5});
  expect_values(st_force.curve.force, {0.0, 600.0, 1200.0});
  EXPECT_EQ(st_moment.id(), "ST1:moment");
  EXPECT_EQ(st_moment.source_test, "ST1");
  EXPECT_TRUE(st_moment.is_moment());
  expect_values(st_moment.curve.displacement, {0.0, 5e-4, 1e-3});
  expect_values(st_moment.curve.force, {0.0, 1.0, 2.0});
  // Both views carry the whole path, as the simulation prescribes it.
  EXPECT_EQ(st_moment.rotation.slip, st_force.curve.displacement);
  EXPECT_EQ(st_force.rotation.rotation, st_moment.curve.displacement);
  EXPECT_EQ(st_moment.lines, (std::vector<std::size_t>{8, 9, 10}));
  EXPECT_NE(st_force.kind(), st_moment.kind());
}

// The dialects met in practice: spreadsheets in decimal-comma locales, RFC 4180 quoting, old Mac
// line ends, a byte-order mark. Each must read as the plain file does.
void expect_same_as_plain(const std::string& text, const std::string& what) {
  const std::string plain =
      "test_id,test_type,normal_force_N,displacement_m,force_N,specimen\n"
      "T1,tension,0,0,0,rod A\nT1,tension,0,1e-6,80.5,rod A\nT1,tension,0,2e-6,160,rod A\n";
  const auto expected = cal::parse_rod_csv(plain, "plain.csv");
  const auto data = cal::parse_rod_csv(text, what);
  ASSERT_EQ(data.tests.size(), 1u) << what;
  EXPECT_EQ(data.tests[0].id(), "T1") << what;
  EXPECT_EQ(data.tests[0].curve.force, expected.tests[0].curve.force) << what;
  EXPECT_EQ(data.tests[0].curve.displacement, expected.tests[0].curve.displacement) << what;
  EXPECT_EQ(data.tests[0].lines, expected.tests[0].lines) << what;
}

TEST(CalibrationLoader, ReadsDelimitersQuotesAndLineEndsOfOtherDialects) {
  expect_same_as_plain(
      "test_id;test_type;normal_force_N;displacement_m;force_N;specimen\n"
      "T1;tension;0;0;0;rod A\nT1;tension;0;1e-6;80,5;rod A\nT1;tension;0;2e-6;160;rod A\n",
      "semicolon and decimal comma");
  expect_same_as_plain(
      "test_id\ttest_type\tnormal_force_N\tdisplacement_m\tforce_N\tspecimen\n"
      "T1\ttension\t0\t0\t0\trod A\nT1\ttension\t0\t1e-6\t80.5\trod A\nT1\ttension\t0\t2e-6\t160\trod A\n",
      "tab");
  expect_same_as_plain(
      "test_id,test_type,normal_force_N,displacement_m,force_N,specimen\r"
      "T1,tension,0,0,0,rod A\rT1,tension,0,1e-6,80.5,rod A\rT1,tension,0,2e-6,160,rod A\r",
      "CR line ends");
  expect_same_as_plain(
      "\xEF\xBB\xBFtest_id,test_type,normal_force_N,displacement_m,force_N,specimen\r\n"
      "\"T1\",\"tension\",0,0,\"0\",\"rod A\"\r\nT1,tension,0,1e-6,80.5,rod A\r\n"
      "T1,tension,0,2e-6,160,rod A",
      "BOM, quotes and CRLF");
}

TEST(CalibrationLoader, QuotedCellsKeepCommasQuotesAndLineBreaks) {
  const std::string text =
      "test_id,test_type,normal_force_N,displacement_m,force_N,specimen\n"
      "T1,tension,0,0,0,\"rod \"\"A\"\", cut\"\n"
      "T1,tension,0,1e-6,80,\"rod \"\"A\"\", cut\"\n"
      "T1,tension,0,2e-6,160,\"two\nlines\"\n"
      "T1,tension,0,3e-6,bad,x\n";
  try {
    (void)cal::parse_rod_csv(text, "quoted.csv");
    FAIL() << "the bad cell was accepted";
  } catch (const bondlab::InputError& error) {
    // The line break inside quotes counts: 'bad' is on line 6.
    EXPECT_EQ(error.where().line, 6u) << error.what();
    EXPECT_EQ(error.where().column, 19u) << error.what();
  }
  const auto data = cal::parse_rod_csv(text.substr(0, text.rfind("T1,")), "quoted.csv");
  ASSERT_EQ(data.tests.size(), 1u);
  EXPECT_EQ(data.tests[0].specimen, "rod \"A\", cut");
  EXPECT_EQ(data.tests[0].lines, (std::vector<std::size_t>{2, 3, 4}));
}

TEST(CalibrationLoader, NamesTheDelimiterAndDecimalCommasInErrors) {
  try {
    (void)cal::parse_rod_csv("test_id|test_type|displacement_m|force_N\nT1|tension|0|0\n", "pipes.csv");
    FAIL();
  } catch (const bondlab::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("the header has a single column"), std::string::npos)
        << error.what();
  }
  try {
    (void)cal::parse_rod_csv(
        "test_id,test_type,displacement_m,force_N\nT1,tension,0,0\nT1,tension,0,001,80,5\n", "commas.csv");
    FAIL();
  } catch (const bondlab::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("a decimal comma?"), std::string::npos) << error.what();
  }
}

TEST(CalibrationLoader, WarnsAboutMagnitudesUnusualForTheDeclaredUnit) {
  const auto data = cal::parse_rod_csv(
      "test_id,test_type,displacement_mm,force_kN\nT1,tension,0,0\nT1,tension,0.01,800\nT1,tension,0.02,1889."
      "3\n",
      "kn.csv");
  ASSERT_EQ(data.warnings.size(), 1u);
  EXPECT_NE(data.warnings[0].find("force_kN: forces up to 1889.3 (1.8893e+06 N) are implausibly large"),
            std::string::npos)
      << data.warnings[0];
  EXPECT_NE(data.warnings[0].find("are the values in N?"), std::string::npos);
  const auto plain = cal::parse_rod_csv(
      "test_id,test_type,displacement_mm,force_kN\nT1,tension,0,0\nT1,tension,0.01,0.8\nT1,tension,0.02,1."
      "9\n",
      "plain.csv");
  EXPECT_TRUE(plain.warnings.empty());
}

TEST(CalibrationLoader, ShippedDatasetsLoad) {
  for (const char* file : {"base_law_paper_values.csv", "paper_like_synthetic.csv"}) {
    const auto data = cal::load_rod_csv(std::filesystem::path(BONDLAB_SOURCE_DIR) / "data/rod" / file);
    EXPECT_EQ(data.tests.size(), 14u) << file;
    EXPECT_GT(data.sample_count(), 7000u) << file;
    EXPECT_TRUE(data.unknown_columns.empty()) << file;
    EXPECT_TRUE(data.warnings.empty()) << file;
  }
}

TEST(CalibrationLoader, MissingFileIsAnInputError) {
  EXPECT_THROW((void)cal::load_rod_csv("/nonexistent/rod.csv"), bondlab::InputError);
}

}  // namespace
