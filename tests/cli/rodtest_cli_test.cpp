#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../support/run_logged.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::testing {
namespace {

TEST(RodtestCli, PaperSuiteWritesEveryOutput) {
  ScratchDirectory out("rodtest_suite");
  const auto result = run_bondlab("rodtest --law paper-rod --suite paper --out " + out.str());
  ASSERT_EQ(result.status, 0) << result.out;
  for (const char* name : {"rod_tests.csv", "summary.json", "envelope.csv", "law.toml"}) {
    EXPECT_TRUE(std::filesystem::exists(out.path() / name)) << name;
  }
  std::ifstream in(out.path() / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  ASSERT_EQ(summary.size(), 7u);
  const double expected_peaks[] = {3500.0, 4044.2, 4406.6, 4684.9, 4913.6};
  int shear = 0;
  for (const auto& test : summary) {
    for (const char* key : {"test_id", "test_type", "normal_force_N", "stiffness_N_per_m", "peak_force_N",
                            "peak_displacement_m", "residual_force_N"}) {
      EXPECT_TRUE(test.contains(key)) << key;
    }
    if (test["test_type"] == "shear") {
      EXPECT_NEAR(test["peak_force_N"].get<double>(), expected_peaks[shear], 0.1);
      EXPECT_NEAR(test["residual_force_N"].get<double>(), 0.2 * test["normal_force_N"].get<double>(), 1e-6);
      ++shear;
    }
  }
  EXPECT_EQ(shear, 5);
  // The law file it wrote is the law it ran.
  EXPECT_EQ(contactlaw::read_law_file(out.path() / "law.toml").parameters, contactlaw::paper_rod());
  EXPECT_NE(result.out.find("4.9136"), std::string::npos) << result.out;
}

TEST(RodtestCli, SingleShearTestWithUnits) {
  ScratchDirectory out("rodtest_single");
  const auto result = run_bondlab(
      "rodtest --test shear --normal-force 4kN --max-displacement 0.3mm --no-plots --out " + out.str());
  ASSERT_EQ(result.status, 0) << result.out;
  std::ifstream in(out.path() / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0]["normal_force_N"].get<double>(), 4000.0);
  EXPECT_NEAR(summary[0]["peak_force_N"].get<double>(), 3500.0 * std::pow(1.0 + 4000.0 / 2100.0, 0.216),
              1e-6);
  EXPECT_FALSE(std::filesystem::exists(out.path() / "rod_tests.png"));
}

TEST(RodtestCli, PaperDemLawTakesTheBondStrength) {
  const auto result = run_bondlab("rodtest --law paper-dem --rtb 1kN --suite paper");
  ASSERT_EQ(result.status, 0) << result.out;
  EXPECT_NE(result.out.find("paper-dem"), std::string::npos);
  EXPECT_NE(result.out.find("1.6600"), std::string::npos) << result.out;  // R_s0 = 1.66 R_tb at F_n = 0
}

TEST(RodtestCli, BadArgumentsGiveAClearMessageAndExitCode2) {
  struct Case {
    std::string arguments;
    std::string message;
  };
  const Case cases[] = {
      {"rodtest --normal-force 4kg --test shear", "expected a force"},
      {"rodtest --law paper-dem", "--rtb"},
      {"rodtest --law /nonexistent/law.toml", "cannot open"},
      {"rodtest --test twist", "twist"},
      {"rodtest --suite paper --test shear", "excludes"},
      {"rodtest --normal-force 2kN", "need --test"},
      {"rodtest --test tension --normal-force 2kN", "shear tests only"},
      {"rodtest --samples 3", "10"},
      {"frobnicate", "frobnicate"},
  };
  for (const auto& c : cases) {
    const auto result = run_bondlab(c.arguments);
    EXPECT_EQ(result.status, 2) << c.arguments << "\n" << result.out;
    EXPECT_NE(result.out.find(c.message), std::string::npos) << c.arguments << "\n" << result.out;
  }
}

TEST(RodtestCli, BadLawFileNamesFileAndLine) {
  ScratchDirectory dir("rodtest_badlaw");
  {
    std::ofstream law(dir.path() / "law.toml");
    law << "format = \"bondlab-law/1\"\nname = \"x\"\n[parameters]\nk_t_N_per_m = -1\n";
  }
  const auto result = run_bondlab("rodtest --law " + (dir.path() / "law.toml").string());
  EXPECT_EQ(result.status, 2) << result.out;
  EXPECT_NE(result.out.find("law.toml:"), std::string::npos) << result.out;
}

// `bondlab --help` lists every subcommand, and each answers --help with its usage and options.
TEST(RodtestCli, HelpOnEveryCommand) {
  const struct {
    const char* command;
    const char* option;  // one option (or, without options, words) its help must show
  } commands[] = {{"rodtest", "--normal-force"}, {"effects", "List the effects"},
                  {"calibrate", "--effects"},    {"diagnose", "--json"},
                  {"prepare", "--config"},       {"biaxial", "--sample"},
                  {"campaign", "--law-samples"}, {"synth", "--kind"}};
  const auto top = run_bondlab("--help");
  ASSERT_EQ(top.status, 0) << top.out;
  // The subcommands the top-level help lists: the first word of each line after "Subcommands:".
  std::set<std::string> listed;
  const auto section = top.out.find("Subcommands:\n");
  ASSERT_NE(section, std::string::npos) << top.out;
  std::istringstream lines(top.out.substr(section + 13));
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    if (std::string word; words >> word) listed.insert(word);
  }
  std::set<std::string> expected;
  for (const auto& c : commands) expected.insert(c.command);
  EXPECT_EQ(listed, expected);
  for (const auto& c : commands) {
    SCOPED_TRACE(c.command);
    const auto help = run_bondlab(std::string(c.command) + " --help");
    EXPECT_EQ(help.status, 0) << help.out;
    EXPECT_NE(help.out.find(std::string(c.command) + " [OPTIONS]"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("-h,--help"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find(c.option), std::string::npos) << help.out;
  }
}

}  // namespace
}  // namespace bondlab::testing
