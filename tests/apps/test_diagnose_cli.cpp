#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "bondlab/contactlaw/law_file.hpp"
#include "cli_runner.hpp"

namespace bondlab::testing {
namespace {

const std::string kDataDir = std::string(BONDLAB_SOURCE_DIR) + "/data/rod/";

TEST(DiagnoseCli, JsonFollowsTheContractAndTheBaseDatasetHasNoMissingEffect) {
  ScratchDirectory out("diagnose_json");
  const auto json_path = (out.path() / "d.json").string();
  const auto result = run_bondlab("diagnose " + kDataDir + "base_law_paper_values.csv --json " + json_path);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream in(json_path);
  const auto d = nlohmann::json::parse(in);
  EXPECT_GT(d["base"]["rmse_N"].get<double>(), 0.0);
  EXPECT_GT(d["base"]["noise_N"].get<double>(), 0.0);
  ASSERT_FALSE(d["segments"].empty());
  for (const char* key : {"test_type", "normal_force_N", "branch", "n", "rmse_N", "bias_N", "systematic"}) {
    EXPECT_TRUE(d["segments"][0].contains(key)) << key;
  }
  ASSERT_EQ(d["candidates"].size(), 9u);  // every built-in effect
  for (const char* key : {"effect", "description", "delta_bic", "delta_aic", "rmse_N", "params"}) {
    EXPECT_TRUE(d["candidates"][0].contains(key)) << key;
  }
  EXPECT_TRUE(d["verdict"]["missing_effects"].empty()) << d["verdict"]["text"];
  EXPECT_TRUE(d["verdict"]["unexplained_segments"].is_array());
  EXPECT_NE(d["verdict"]["text"].get<std::string>().find("No missing effect"), std::string::npos);
  EXPECT_NE(result.output.find("Verdict:"), std::string::npos);
}

TEST(DiagnoseCli, BadInputExitsTwoAndNamesTheLine) {
  ScratchDirectory dir("diagnose_bad");
  {
    std::ofstream csv(dir.path() / "bad.csv");
    csv << "test_id,test_type,normal_force_N,displacement_m,force_N\nS1,shear,0,0,0\nS1,shear,0,1e-6,abc\n";
  }
  const auto result = run_bondlab("diagnose " + (dir.path() / "bad.csv").string() + " --out " +
                                  (dir.path() / "out").string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("bad.csv:3:"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  EXPECT_EQ(run_bondlab("diagnose " + kDataDir + "base_law_paper_values.csv --effects no_such").exit_code, 2);
}

TEST(CalibrateCli, EffectsAreFittedAndWrittenToTheLawFile) {
  ScratchDirectory out("calibrate_effects");
  const auto result = run_bondlab(
      "calibrate " + kDataDir +
      "paper_like_synthetic.csv --effects shear_softening,crush_restiffening --no-plots --out " + out.str());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto law = contactlaw::read_law_file(out.path() / "law.toml");
  ASSERT_EQ(law.effects.size(), 2u);
  EXPECT_GT(law.effects.at("shear_softening").at("delta_soft"), 0.0);
  EXPECT_GT(law.effects.at("crush_restiffening").at("drop"), 0.3);
  // The extended law runs in rodtest as it is.
  EXPECT_EQ(run_bondlab("rodtest --suite paper --law " + (out.path() / "law.toml").string()).exit_code, 0);
  EXPECT_EQ(run_bondlab("calibrate " + kDataDir + "paper_like_synthetic.csv --effects nope").exit_code, 2);
}

}  // namespace
}  // namespace bondlab::testing
