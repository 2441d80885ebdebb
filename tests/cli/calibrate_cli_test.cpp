// End to end: `bondlab calibrate` on dataset (a) writes law.toml and report.json; the law file runs
// in `bondlab rodtest` and reproduces the fitted strengths; bad input exits 2 and writes nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/run_logged.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/paper_values.hpp"

namespace cl = bondlab::contactlaw;
namespace fs = std::filesystem;

namespace {

const fs::path kSource(BONDLAB_SOURCE_DIR);

int run(const std::string& arguments) {
  const std::string command = std::string("'") + BONDLAB_EXECUTABLE + "' " + arguments + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path scratch(const std::string& name) {
  const auto dir = fs::path(BONDLAB_BINARY_DIR) / "tests_scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(CalibrationCommand, CalibratesDatasetAAndTheLawRunsInRodtest) {
  const auto out = scratch("calibrate_a");
  const auto data = kSource / "data/rod/base_law_paper_values.csv";
  ASSERT_EQ(run("calibrate '" + data.string() + "' --out '" + out.string() + "' --no-plots"), 0);
  for (const char* file : {"law.toml", "report.json", "fitted_curves.csv", "envelope_fit.csv"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const auto report = read_json(out / "report.json");
  // The paper's values lie within the reported 95 % intervals.
  const std::pair<const char*, double> truth[] = {{"R_s0", bondlab::paper::eq1_R_s0},
                                                  {"m", bondlab::paper::eq1_m},
                                                  {"n", bondlab::paper::eq1_n},
                                                  {"R_tb", bondlab::paper::eq1_R_tb},
                                                  {"mu", bondlab::paper::eq1_mu}};
  for (const auto& [name, value] : truth) {
    const auto& p = report["parameters"][name];
    ASSERT_TRUE(p["ci95"].is_array()) << name;
    EXPECT_LE(p["ci95"][0].get<double>(), value) << name;
    EXPECT_GE(p["ci95"][1].get<double>(), value) << name;
    EXPECT_FALSE(p["at_bound"].get<bool>()) << name;
  }
  for (const char* name : {"k_t", "k_c", "k_s", "R_tb", "R_cb", "R_s0", "m", "n", "mu"}) {
    EXPECT_TRUE(report["parameters"].contains(name)) << name;
  }
  EXPECT_TRUE(report["parameters"]["R_cb"]["stderr"].is_null());
  EXPECT_GT(report["rmse_N"]["overall"].get<double>(), 0.0);
  EXPECT_EQ(report["rmse_N"]["per_test"].size(), 14u);
  EXPECT_TRUE(report["correlation"]["names"].is_array());

  const auto law = cl::read_law_file(out / "law.toml");
  const auto rod = scratch("rodtest_fitted");
  ASSERT_EQ(
      run("rodtest --law '" + (out / "law.toml").string() + "' --out '" + rod.string() + "' --no-plots"), 0);
  const auto summary = read_json(rod / "summary.json");
  ASSERT_EQ(summary.size(), 7u);
  for (const auto& test : summary) {
    const std::string type = test["test_type"];
    const double peak = test["peak_force_N"];
    if (type == "tension") {
      EXPECT_NEAR(peak, law.parameters.R_tb, 1e-6 * law.parameters.R_tb);
    }
    if (type == "shear") {
      const double expected = cl::peak_shear_strength(law.parameters, test["normal_force_N"].get<double>());
      EXPECT_NEAR(peak, expected, 1e-6 * expected);
      // ... and the fitted envelope is within 3 % of the paper's at every shear normal force.
      const double paper_peak =
          cl::peak_shear_strength(cl::paper_rod(), test["normal_force_N"].get<double>());
      EXPECT_NEAR(peak, paper_peak, 0.03 * paper_peak);
    }
  }
}

TEST(CalibrationCommand, BadInputExitsTwoAndWritesNothing) {
  // Each bad file: exit 2, a message naming the file, the line and what is wrong there, no output.
  const struct {
    const char* file;
    const char* line;     // file:line: of the offending cell
    const char* problem;  // a word of the message that names what is wrong
  } files[] = {{"nan.csv", ":4:", "nan"},
               {"truncated.csv", ":5:", "truncated"},
               {"two_types.csv", ":4:", "T1"},
               {"empty.csv", ":1:", "empty"},
               {"torsion_without_rotation_columns.csv", ":5:", "rotation_<unit>"},
               {"moment_without_rotation.csv", ":1:", "needs a rotation column"},
               {"rotation_nan.csv", ":3:", "rotation_rad"}};
  const auto log_dir = scratch("bad_logs");
  fs::create_directories(log_dir);
  for (const auto& f : files) {
    SCOPED_TRACE(f.file);
    const auto out = scratch(std::string("bad_") + f.file);
    const auto data = kSource / "tests/calibration/bad_inputs" / f.file;
    const auto o = bondlab::testing::run_logged(std::string("'") + BONDLAB_EXECUTABLE + "' calibrate '" +
                                                    data.string() + "' --out '" + out.string() + "'",
                                                log_dir / "log");
    EXPECT_EQ(o.status, 2) << o.out;
    EXPECT_NE(o.out.find(std::string(f.file) + f.line), std::string::npos) << o.out;
    EXPECT_NE(o.out.find(f.problem), std::string::npos) << o.out;
    EXPECT_FALSE(fs::exists(out));
  }
  // A bad --fix names the parameter and what it may be.
  const auto out = scratch("bad_fix");
  const auto data = kSource / "data/rod/base_law_paper_values.csv";
  const auto fix = [&](const std::string& assignment) {
    return bondlab::testing::run_logged(std::string("'") + BONDLAB_EXECUTABLE + "' calibrate '" +
                                            data.string() + "' --out '" + out.string() + "' --fix " +
                                            assignment,
                                        log_dir / "log");
  };
  const auto unknown = fix("q=1");
  EXPECT_EQ(unknown.status, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("unknown parameter 'q'"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("k_t, k_c, k_s, R_tb, R_cb, R_s0, m, n, mu"), std::string::npos) << unknown.out;
  const auto outside = fix("n=2");
  EXPECT_EQ(outside.status, 2) << outside.out;
  EXPECT_NE(outside.out.find("for n lies outside [0.000001, 1.000000]"), std::string::npos) << outside.out;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

namespace {

// `synth --kind defective-specimen` then `calibrate --bootstrap`: the outlier is named in
// report.json, and bootstrap_laws.csv holds one law per successful resample.
TEST(CalibrationCommand, LabLikeDataNamesTheOutlierAndWritesTheBootstrapLaws) {
  const auto out = scratch("calibrate_defective");
  fs::create_directories(out);
  const auto data = out / "defective.csv";
  ASSERT_EQ(run("synth --kind defective-specimen --seed 3 --samples 150 --out '" + data.string() + "'"), 0);
  ASSERT_EQ(run("calibrate '" + data.string() + "' --fix m=1 --bootstrap 3 --out '" + (out / "fit").string() +
                "' --no-plots"),
            0);
  const auto report = read_json(out / "fit" / "report.json");
  ASSERT_EQ(report["outlier_tests"].size(), 1u);
  EXPECT_EQ(report["outlier_tests"][0]["test_id"], "S4kN-b");
  std::ifstream laws(out / "fit" / "bootstrap_laws.csv");
  std::string line;
  int rows = -1;  // the header
  while (std::getline(laws, line)) ++rows;
  EXPECT_EQ(rows, report["bootstrap"]["replicates"].get<int>());
  EXPECT_GT(rows, 0);
  EXPECT_EQ(run("synth --kind no-such-kind --out '" + (out / "x.csv").string() + "'"), 2);
}

}  // namespace

namespace {

// `synth --kind shear-torsion` (made with bond_rolling at its typical values) then `calibrate`: the
// rotation tests make calibrate fit bond_rolling, and its four parameters' 95 % intervals hold the
// values the data were made with; law.toml carries the effect.
TEST(CalibrationCommand, TorsionDataGiveBondRollingWithIntervalsThatHoldTheTruth) {
  const auto dir = scratch("shear_torsion");
  fs::create_directories(dir);
  const auto data = dir / "data.csv";
  const auto out = dir / "calibrated";
  ASSERT_EQ(run("synth --kind shear-torsion --samples 120 --seed 3 --out '" + data.string() + "'"), 0);
  ASSERT_EQ(run("calibrate '" + data.string() + "' --out '" + out.string() + "' --no-plots"), 0);
  const auto report = read_json(out / "report.json");
  ASSERT_TRUE(report.contains("effects")) << report.dump(1);
  const auto* effect = cl::EffectRegistry::instance().find("bond_rolling");
  ASSERT_NE(effect, nullptr);
  for (const auto& p : effect->parameters()) {
    const std::string name = "bond_rolling." + p.name;
    SCOPED_TRACE(name);
    ASSERT_TRUE(report["effects"].contains(name)) << report["effects"].dump(1);
    const auto& e = report["effects"][name];
    ASSERT_FALSE(e["ci95"][0].is_null()) << e.dump();
    EXPECT_LE(e["ci95"][0].get<double>(), p.typical) << e.dump();
    EXPECT_GE(e["ci95"][1].get<double>(), p.typical) << e.dump();
  }
  const auto law = cl::read_law_file(out / "law.toml");
  ASSERT_TRUE(law.effects.count("bond_rolling")) << "law.toml without bond_rolling";
  EXPECT_GT(law.effects.at("bond_rolling").at("k_r"), 0.0);
}

}  // namespace
