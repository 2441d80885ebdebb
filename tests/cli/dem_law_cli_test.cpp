// End to end: a law file with [effects] runs in `bondlab biaxial` (not dropped), resumes bit for
// bit with its extended state, and what the DEM cannot build is refused with exit code 2; and
// `bondlab rodtest --engine dem` agrees with the rod driver.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_logged.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kWork =
    fs::path(BONDLAB_BINARY_DIR) / "tests" / "dem" / ("law_cli_work." + std::to_string(::getpid()));

using bondlab::testing::Outcome;

Outcome run(const std::string& arguments) { return bondlab::testing::run_bondlab(arguments, kWork); }

std::string read(const fs::path& p) { return bondlab::testing::read_file(p); }

// The DEM's law (Table 1, Eq. 2, R_tb = 1 kN) with or without effects that act in a biaxial test.
std::string dem_law(const std::string& effects) {
  return "format = \"bondlab-law/1\"\nname = \"dem\"\n[parameters]\nk_t_N_per_m = 1.5e8\nk_c_N_per_m = "
         "1.5e8\n"
         "k_s_N_per_m = 1.0e8\nR_tb_N = 1000.0\nR_cb_N = inf\nR_s0_N = 1660.0\nm = 1.0\nn = 0.216\n"
         "mu = 0.5\n" +
         effects;
}

class DemLawCli : public testing::Test {
 protected:
  // One small prepared sample for the suite.
  static void SetUpTestSuite() {
    bondlab::testing::reset_directory(kWork);
    prepared = run(std::string("prepare --config ") + BONDLAB_SOURCE_DIR +
                   "/data/dem/paper.toml --set sample.n_discs=150 --set sample.width=0.07 "
                   "--set preparation.layers=2 --out " +
                   sample().string());
  }
  static fs::path sample() { return kWork / "sample.h5"; }
  static inline Outcome prepared;
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(kWork, ignored);
  }
};

TEST_F(DemLawCli, EffectsRunInTheBiaxialTestAndResumeBitForBit) {
  ASSERT_EQ(prepared.status, 0) << prepared.out;
  const fs::path base = kWork / "base.toml", extended = kWork / "extended.toml";
  std::ofstream(base) << dem_law("");
  std::ofstream(extended) << dem_law(
      "[effects.shear_softening]\ndelta_soft = 3e-5\n[effects.residual_cohesion]\nc_r = 300.0\n"
      "[effects.tension_softening]\ndelta_t = 1e-5\n");
  const std::string test = "biaxial --sample " + sample().string() +
                           " --sigma3 100kPa --no-plots --no-progress --set biaxial.max_axial_strain=0.01 "
                           "--set biaxial.checkpoint_every=1000 --set biaxial.snapshot_every=0.005";
  auto o = run(test + " --law " + base.string() + " --out " + (kWork / "base").string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = run(test + " --law " + extended.string() + " --out " + (kWork / "whole").string());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string whole = read(kWork / "whole" / "series.csv");
  ASSERT_GT(whole.size(), 100u);
  EXPECT_NE(whole, read(kWork / "base" / "series.csv")) << "the effects were not applied";
  const std::string summary = read(kWork / "whole" / "summary.json");
  EXPECT_NE(summary.find("shear_softening"), std::string::npos) << summary;
  // Killed between two checkpoints while shearing, then resumed: the same series.
  std::istringstream rows(whole);
  std::string line;
  std::getline(rows, line);
  std::vector<long long> steps;
  while (std::getline(rows, line)) steps.push_back(std::stoll(line.substr(0, line.find(','))));
  ASSERT_GT(steps.size(), 4u);
  long long kill = (steps.front() + steps.back()) / 2;
  if (kill % 1000 == 0) ++kill;
  ASSERT_GT(kill - steps.front(), 1000) << "the kill must come after a checkpoint";
  const fs::path dir = kWork / "killed";
  o = run(test + " --law " + extended.string() + " --out " + dir.string() + " --kill-at-step " +
          std::to_string(kill));
  EXPECT_EQ(o.status, 128 + SIGKILL) << o.out;
  o = run(test + " --law " + extended.string() + " --out " + dir.string() + " --resume");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(read(dir / "series.csv"), whole);
}

TEST_F(DemLawCli, WhatTheDemCannotBuildIsRefusedByName) {
  ASSERT_EQ(prepared.status, 0) << prepared.out;
  const fs::path unknown = kWork / "unknown.toml";
  std::ofstream(unknown) << dem_law("[effects.no_such_effect]\nx = 1.0\n");
  auto o = run("biaxial --sample " + sample().string() + " --sigma3 100kPa --law " + unknown.string() +
               " --out " + (kWork / "never").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("no_such_effect"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(kWork / "never"));
  const fs::path rod = kWork / "rod_with_effects.toml";
  std::ofstream(rod) << dem_law("[effects.shear_softening]\ndelta_soft = 3e-5\n");
  o = run("biaxial --sample " + sample().string() + " --sigma3 100kPa --rtb 1kN --envelope-from " +
          rod.string() + " --out " + (kWork / "never").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("shear_softening"), std::string::npos) << o.out;
}

class DemRodCli : public testing::Test {
 protected:
  static void SetUpTestSuite() { fs::create_directories(kWork); }
};

TEST_F(DemRodCli, RodtestInTheDemAgreesWithTheRodDriverAndWritesTheSameFiles) {
  const fs::path rod = kWork / "rod_engine", dem = kWork / "dem_engine";
  auto o = run("rodtest --effect shear_softening,crush_restiffening --samples 100 --no-plots --out " +
               rod.string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = run("rodtest --engine dem --effect shear_softening,crush_restiffening --samples 100 --no-plots --out " +
          dem.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("DEM engine (two discs) vs rod driver"), std::string::npos) << o.out;
  for (const char* file : {"rod_tests.csv", "summary.json", "envelope.csv", "law.toml"}) {
    EXPECT_TRUE(fs::exists(dem / file)) << file;
  }
  // The law and its envelope do not depend on the driver: the same bytes.
  EXPECT_EQ(read(dem / "law.toml"), read(rod / "law.toml"));
  EXPECT_EQ(read(dem / "envelope.csv"), read(rod / "envelope.csv"));
  // The curves: the same tests and samples, every displacement and force the same to rounding
  // (1e-9 of the test's largest value, the agreement the command itself requires; both drivers
  // insert each failure point where their own arithmetic finds it).
  const auto rows = [](const fs::path& csv) {
    std::vector<std::vector<std::string>> out;
    std::istringstream lines(read(csv));
    for (std::string line; std::getline(lines, line);) {
      std::vector<std::string> cells;
      std::istringstream cell_stream(line);
      for (std::string cell; std::getline(cell_stream, cell, ',');) cells.push_back(cell);
      out.push_back(cells);
    }
    return out;
  };
  const auto a = rows(rod / "rod_tests.csv"), b = rows(dem / "rod_tests.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 700u);  // 7 tests of 100 samples and their failure points
  EXPECT_EQ(a.front(), b.front());
  std::map<std::string, std::array<double, 2>> scale;  // per test: largest |u|, largest |F|
  for (std::size_t k = 1; k < a.size(); ++k) {
    auto& s = scale[a[k].at(0)];
    s[0] = std::max(s[0], std::fabs(std::stod(a[k].at(3))));
    s[1] = std::max(s[1], std::fabs(std::stod(a[k].at(4))));
  }
  for (std::size_t k = 1; k < a.size(); ++k) {
    SCOPED_TRACE("rod_tests.csv line " + std::to_string(k + 1));
    ASSERT_EQ(a[k].size(), 5u);
    ASSERT_EQ(b[k].size(), 5u);
    EXPECT_EQ(std::vector(a[k].begin(), a[k].begin() + 3), std::vector(b[k].begin(), b[k].begin() + 3));
    const auto& s = scale[a[k][0]];
    EXPECT_NEAR(std::stod(b[k][3]), std::stod(a[k][3]), 1e-9 * s[0]);
    EXPECT_NEAR(std::stod(b[k][4]), std::stod(a[k][4]), 1e-9 * s[1]);
  }
  // The summaries: the same failures, every figure the same to rounding.
  const auto rod_summary = nlohmann::json::parse(read(rod / "summary.json"));
  const auto dem_summary = nlohmann::json::parse(read(dem / "summary.json"));
  ASSERT_EQ(rod_summary.size(), 7u);
  ASSERT_EQ(dem_summary.size(), rod_summary.size());
  for (std::size_t t = 0; t < rod_summary.size(); ++t) {
    const auto& x = rod_summary[t];
    const auto& y = dem_summary[t];
    SCOPED_TRACE(x.at("test_id").get<std::string>());
    ASSERT_EQ(x.size(), y.size());
    for (const auto& [key, value] : x.items()) {
      if (value.is_number()) {
        const double v = value.get<double>();
        EXPECT_NEAR(y.at(key).get<double>(), v, 1e-9 * std::fabs(v)) << key;
      } else {
        EXPECT_EQ(y.at(key), value) << key;
      }
    }
  }
  o = run("rodtest --engine lammps");
  EXPECT_EQ(o.status, 2) << o.out;
}

}  // namespace
