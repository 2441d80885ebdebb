// The specifications of `calibrate --triaxial ... --free KEY=LO:HI` (specimen/free_parameter.hpp)
// and the measured curves that come with them: every bad one is refused naming the option and its
// key (or the file, line and column), end to end with exit code 2 before anything is written. Its
// fuzz target is fuzz/free_spec_fuzz.cpp; the measured curves' is fuzz/measured_csv_fuzz.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/run_logged.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/specimen/free_parameter.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::specimen::parse_free_parameter;

struct BadFree {
  const char* text;
  const char* message;  // a prefix of the message
};

class FreeInput : public ::testing::TestWithParam<BadFree> {};

// "contact.mu=0.7:0.3" -> "contact_mu_0_7_0_3" (CTest names the cases by it; the index keeps them apart).
std::string case_name(const ::testing::TestParamInfo<BadFree>& info) {
  std::string name = std::to_string(info.index) + "_" + info.param.text;
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

TEST_P(FreeInput, IsRefusedNamingItsKey) {
  const auto& bad = GetParam();
  try {
    (void)parse_free_parameter(bad.text);
    ADD_FAILURE() << bad.text << ": accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(error.message().rfind(bad.message, 0), 0u)
        << bad.text << ":\n  got      " << error.message() << "\n  expected " << bad.message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, FreeInput,
    ::testing::Values(
        BadFree{"", "--free : expected KEY=LO:HI"},
        BadFree{"contact.mu", "--free contact.mu: expected KEY=LO:HI"},
        BadFree{"contact.mu=0.3", "--free contact.mu=0.3: expected KEY=LO:HI"},
        BadFree{"mu=0.3:0.7", "--free mu: unknown key"}, BadFree{"contact.mu=:0.7", "--free contact.mu:"},
        BadFree{"contact.mu=0.3:", "--free contact.mu:"}, BadFree{"contact.mu=abc:0.7", "--free contact.mu:"},
        BadFree{"contact.mu=0.7:0.3", "--free contact.mu: LO (0.7) must be below HI (0.3)"},
        BadFree{"contact.mu=0.5:0.5", "--free contact.mu: LO (0.5) must be below HI (0.5)"},
        BadFree{"contact.mu=nan:0.7", "--free contact.mu:"},
        BadFree{"contact.mu=0:inf", "--free contact.mu:"}, BadFree{"rtb=1kPa:2kPa", "--free rtb:"},
        BadFree{"rtb=-1kN:2kN", "--free rtb: R_tb cannot be negative"},
        BadFree{"rtb=1kN:2kN:3kN", "--free rtb:"},
        BadFree{"sample.n_discs=100:200", "--free sample.n_discs: a key of the samples' preparation"},
        BadFree{"preparation.layers=2:4", "--free preparation.layers: a key of the samples' preparation"},
        BadFree{"sigma3=1kPa:2kPa", "--free sigma3: σ3 cannot be free"},
        BadFree{"contact.no_such=0:1", "--free contact.no_such:"},
        BadFree{"effects.rolling_friction=0:1",
                "--free effects.rolling_friction: expected effects.NAME.PARAMETER"},
        BadFree{"effects.no_such.x=0:1", "--free effects.no_such.x: unknown effect 'no_such'"},
        BadFree{"effects.rolling_friction.no_such=0:1",
                "--free effects.rolling_friction.no_such: effect rolling_friction has no parameter"},
        BadFree{"effects.rolling_friction.mu_r=0:1e9",
                "--free effects.rolling_friction.mu_r: 1e9 is outside the parameter's bounds"}),
    case_name);

TEST(FreeInputList, AKeyGivenTwiceOrNoneIsRefused) {
  EXPECT_THROW((void)bondlab::specimen::parse_free_parameters({}), bondlab::InputError);
  try {
    (void)bondlab::specimen::parse_free_parameters({"contact.mu=0.3:0.7", "contact.mu=0.2:0.6"});
    ADD_FAILURE() << "accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(error.message(), "--free contact.mu: given twice");
  }
}

// End to end: exit 2 naming the key (or the measured file's line and column), no output directory.
TEST(FreeInputCli, BadSpecificationsStopTheCalibrationBeforeAnythingIsWritten) {
  const fs::path work = fs::temp_directory_path() / ("bondlab_free_input." + std::to_string(::getpid()));
  bondlab::testing::reset_directory(work);
  const auto campaign = work / "specimens.toml";
  std::ofstream(campaign) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                          << "/data/dem/paper.toml\"\nset = [\"sample.n_discs=60\", \"sample.width=0.06\"]\n"
                             "seeds = [3]\n[run]\nrtb = \"1kN\"\n";
  const std::string header = "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n";
  std::ofstream(work / "measured.csv")
      << header
      << "50,0.001,20,0\n50,0.002,30,0\n50,0.003,35,0\n150,0.001,50,0\n150,0.002,80,0\n150,0.003,90,0\n";
  std::ofstream(work / "percent.csv") << header << "50,0.001,20,0\n50,2,30,0\n";
  const auto out = work / "out";
  const auto calibrate = [&](const std::string& measured, const std::string& free) {
    return bondlab::testing::run_logged(std::string(BONDLAB_EXECUTABLE) + " calibrate --triaxial " +
                                            (work / measured).string() + " --campaign " + campaign.string() +
                                            free + " --out " + out.string() + " --no-progress --no-plots",
                                        work / "log.txt");
  };
  const struct {
    const char* measured;
    const char* free;
    const char* expected;
  } cases[] = {
      {"measured.csv", " --free contact.mu=0.7:0.3", "--free contact.mu: LO (0.7) must be below HI (0.3)"},
      {"measured.csv", " --free rtb=1kPa:2kPa", "--free rtb:"},
      {"measured.csv", " --free sample.n_discs=100:200", "--free sample.n_discs: a key of the samples'"},
      {"measured.csv", " --free effects.no_such.x=0:1", "--free effects.no_such.x: unknown effect"},
      {"measured.csv", " --free contact.mu=0.3:0.7 --free contact.mu=0.2:0.6",
       "--free contact.mu: given twice"},
      {"measured.csv", " --free contact.mu", "--free contact.mu: expected KEY=LO:HI"},
      {"percent.csv", " --free contact.mu=0.3:0.7", "percent.csv:3:4: axial_strain: 2 is not a strain"},
  };
  for (const auto& c : cases) {
    const auto o = calibrate(c.measured, c.free);
    EXPECT_EQ(o.status, 2) << c.free << ": " << o.out;
    EXPECT_NE(o.out.find(c.expected), std::string::npos) << c.free << ": " << o.out;
    EXPECT_FALSE(fs::exists(out)) << c.free;
  }
  fs::remove_all(work);
}

}  // namespace
