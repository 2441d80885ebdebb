// The laboratory curves of `campaign --measured FILE.csv` (campaign/measured.hpp): every bad input
// is refused at file:line:column with what was expected, and end to end with exit code 2 before
// anything is prepared or run. What is accepted keeps the reader's promises.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../support/run_logged.hpp"
#include "bondlab/campaign/measured.hpp"
#include "bondlab/common/input_error.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::campaign::parse_measured;

const std::string kHeader = "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n";

struct BadInput {
  const char* what;
  std::string text;
  std::string where_and_why;  // "lab.csv:LINE:COLUMN: ..." (a prefix of the message)
};

class MeasuredInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(MeasuredInput, IsRefusedAtItsLineAndColumn) {
  const auto& bad = GetParam();
  try {
    (void)parse_measured(bad.text, "lab.csv");
    ADD_FAILURE() << bad.what << ": accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(std::string(error.what()).rfind(bad.where_and_why, 0), 0u)
        << bad.what << ":\n  got      " << error.what() << "\n  expected " << bad.where_and_why;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, MeasuredInput,
    ::testing::Values(
        BadInput{"empty file", "", "lab.csv:1:1: empty file"},
        BadInput{"header only", kHeader, "lab.csv:2:1: no rows"},
        BadInput{"missing column", "sigma3_kPa,axial_strain,q_kPa\n50,0,0\n",
                 "lab.csv:1:30: missing column volumetric_strain"},
        BadInput{"unknown unit", "sigma3_psi,axial_strain,q_kPa,volumetric_strain\n50,0,0,0\n",
                 "lab.csv:1:1: column sigma3_psi: unknown pressure unit 'psi'"},
        BadInput{"duplicated column", "sigma3_kPa,axial_strain,q_kPa,volumetric_strain,q_kPa\n50,0,0,0,0\n",
                 "lab.csv:1:49: column 'q_kPa' appears twice"},
        BadInput{"text in a number", kHeader + "50,0,0,0\n50,0.01,abc,0\n",
                 "lab.csv:3:9: q_kPa: expected a finite number, got 'abc'"},
        BadInput{"NaN", kHeader + "50,0,0,nan\n", "lab.csv:2:8: volumetric_strain: expected a finite number"},
        BadInput{"infinity", kHeader + "inf,0,0,0\n", "lab.csv:2:1: sigma3_kPa: expected a finite number"},
        BadInput{"sigma3 not positive", kHeader + "0,0,0,0\n", "lab.csv:2:1: sigma3 must be positive"},
        BadInput{"sigma3 in Pa under a kPa column", kHeader + "5e7,0,0,0\n",
                 "lab.csv:2:1: sigma3_kPa: 5e7 is beyond 1 GPa"},
        BadInput{"q of absurd magnitude", kHeader + "50,0,1e300,0\n",
                 "lab.csv:2:6: q_kPa: 1e300 is beyond 1 GPa"},
        BadInput{"axial strain in percent", kHeader + "50,0,0,0\n50,5,10,0\n",
                 "lab.csv:3:4: axial_strain: 5 is not a strain in [0, 1) (a percentage?"},
        BadInput{"negative axial strain", kHeader + "50,-0.01,0,0\n",
                 "lab.csv:2:4: axial_strain: -0.01 is not a strain in [0, 1)"},
        BadInput{"volumetric strain in percent", kHeader + "50,0,0,-2.5\n",
                 "lab.csv:2:8: volumetric_strain: -2.5 is not a strain in (-1, 1)"},
        BadInput{"axial strain running backwards", kHeader + "50,0.02,0,0\n50,0.01,1,0\n",
                 "lab.csv:3:4: axial_strain runs backwards"},
        BadInput{"row too short", kHeader + "50,0,0\n",
                 "lab.csv:2:7: expected 4 cells as in the header, found 3"},
        BadInput{"decimal comma with a comma delimiter", kHeader + "50,0,1,5,0\n",
                 "lab.csv:2:10: expected 4 cells as in the header, found 5 (a decimal comma?"},
        BadInput{"NUL byte", kHeader + std::string("50,0\0,0,0\n", 10),
                 "lab.csv:2:5: NUL byte inside a cell"}));

TEST(MeasuredInputAccepted, CurvesBySigma3InFileOrderWithUnitsToSi) {
  const auto curves = parse_measured(
      "# a laboratory file\nsigma3_MPa;axial_strain;q_kPa;volumetric_strain\n0,1;0;0;0\n0,05;0;0;0\n"
      "0,1;0,01;120,5;-0,001\n0,05;0,02;60;0,002\n",
      "lab.csv");
  ASSERT_EQ(curves.size(), 2u);
  EXPECT_DOUBLE_EQ(curves[0].sigma3, 1e5);  // the first sigma3 in the file comes first
  EXPECT_DOUBLE_EQ(curves[1].sigma3, 5e4);
  ASSERT_EQ(curves[0].q.size(), 2u);
  EXPECT_DOUBLE_EQ(curves[0].q[1], 120.5e3);
  EXPECT_DOUBLE_EQ(curves[0].volumetric_strain[1], -0.001);
  EXPECT_DOUBLE_EQ(curves[1].axial_strain[1], 0.02);
}

TEST(MeasuredInputCli, ABadFileStopsTheCampaignBeforeAnythingIsWritten) {
  const fs::path work = fs::temp_directory_path() / ("bondlab_measured." + std::to_string(::getpid()));
  bondlab::testing::reset_directory(work);
  const auto config = work / "c.toml";
  std::ofstream(config) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                        << "/data/dem/paper.toml\"\nset = [\"sample.n_discs=60\", \"sample.width=0.06\"]\n"
                           "[run]\nrtb = \"1kN\"\n[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\"]\n";
  std::ofstream(work / "lab.csv") << kHeader << "50,0,0,0\n50,5,10,0\n";
  const auto out = work / "campaign";
  const auto o = bondlab::testing::run_logged(std::string(BONDLAB_EXECUTABLE) + " campaign --config " +
                                                  config.string() + " --out " + out.string() +
                                                  " --no-progress --measured " + (work / "lab.csv").string(),
                                              work / "log.txt");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("lab.csv:3:4: axial_strain: 5 is not a strain"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(work);
}

}  // namespace
