#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/run_logged.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/paper_values.hpp"

namespace bondlab::testing {
namespace {

const std::string kDataDir = std::string(BONDLAB_SOURCE_DIR) + "/data/rod/";

TEST(DiagnoseCli, JsonFollowsTheContractAndTheBaseDatasetHasNoMissingEffect) {
  ScratchDirectory out("diagnose_json");
  const auto json_path = (out.path() / "d.json").string();
  const auto result = run_bondlab("diagnose " + kDataDir + "base_law_paper_values.csv --json " + json_path);
  ASSERT_EQ(result.status, 0) << result.out;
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
  EXPECT_NE(result.out.find("Verdict:"), std::string::npos);
}

TEST(DiagnoseCli, BadInputExitsTwoAndNamesTheLine) {
  ScratchDirectory dir("diagnose_bad");
  {
    std::ofstream csv(dir.path() / "bad.csv");
    csv << "test_id,test_type,normal_force_N,displacement_m,force_N\nS1,shear,0,0,0\nS1,shear,0,1e-6,abc\n";
  }
  const auto result = run_bondlab("diagnose " + (dir.path() / "bad.csv").string() + " --out " +
                                  (dir.path() / "out").string());
  EXPECT_EQ(result.status, 2) << result.out;
  EXPECT_NE(result.out.find("bad.csv:3:"), std::string::npos) << result.out;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  EXPECT_EQ(run_bondlab("diagnose " + kDataDir + "base_law_paper_values.csv --effects no_such").status, 2);
}

// data/rod/paper_like_synthetic.csv is drawn (data/rod/README.md, calibration/src/synthetic.cpp)
// with, in shear under F_n > 0, a linear fall from the peak to μF_n over 0.2 u_p (u_p = R_sb/(0.94 k_s),
// the slip at the peak of a curve whose secant stiffness there is 6 % below k_s), and in
// compression, after crushing, 0.2 k_c over 0.35 R_cb/k_c, then a rise to 1.1 k_c over
// 0.15 R_cb/k_c; with 1 % specimen scatter of strengths and stiffnesses. The two effects describe
// these shapes with one parameter set, so the fitted values must lie within the generator's range:
// delta_soft between the softening slips at 2 and 8 kN, drop between 1 − 0.335 (the mean stiffness
// over the crushed and transition zones, 0.335 k_c) and 1 − 0.2 (the crushed zone's), delta_r between
// the crushed zone's length and that plus the transition; each widened by three standard deviations
// of two specimens' scatter (3·√2 %).
TEST(CalibrateCli, EffectsAreFittedAndWrittenToTheLawFile) {
  ScratchDirectory out("calibrate_effects");
  const auto result = run_bondlab(
      "calibrate " + kDataDir +
      "paper_like_synthetic.csv --effects shear_softening,crush_restiffening --no-plots --out " + out.str());
  ASSERT_EQ(result.status, 0) << result.out;
  const auto law = contactlaw::read_law_file(out.path() / "law.toml");
  // The two effects fitted, and the replicates' scatter of the strengths beside them (about the
  // generator's 1 %): the DEM inherits both.
  ASSERT_EQ(law.effects.size(), 3u);
  ASSERT_TRUE(law.effects.count("shear_softening") && law.effects.count("crush_restiffening"));
  ASSERT_TRUE(law.effects.count("strength_scatter"));
  EXPECT_GT(law.effects.at("strength_scatter").at("cv"), 0.002);
  EXPECT_LT(law.effects.at("strength_scatter").at("cv"), 0.05);
  const auto truth = contactlaw::paper_rod();
  const double scatter = 3.0 * std::sqrt(2.0) * 0.01;
  const auto softening_slip = [&](double f_n) {
    return 0.2 * contactlaw::peak_shear_strength(truth, f_n) / (0.94 * truth.k_s);
  };
  const double delta_soft = law.effects.at("shear_softening").at("delta_soft");
  EXPECT_GT(delta_soft, softening_slip(2000.0) * (1.0 - scatter));
  EXPECT_LT(delta_soft, softening_slip(8000.0) * (1.0 + scatter));
  const double drop = law.effects.at("crush_restiffening").at("drop");
  EXPECT_GT(drop, (1.0 - 0.335) * (1.0 - scatter));
  EXPECT_LT(drop, 0.8 * (1.0 + scatter));
  const double delta_r = law.effects.at("crush_restiffening").at("delta_r");
  EXPECT_GT(delta_r, 0.35 * truth.R_cb / truth.k_c * (1.0 - scatter));
  EXPECT_LT(delta_r, 0.5 * truth.R_cb / truth.k_c * (1.0 + scatter));
  std::printf("fitted effects: delta_soft %.4g m (generator %.4g .. %.4g), drop %.4f, delta_r %.4g m\n",
              delta_soft, softening_slip(2000.0), softening_slip(8000.0), drop, delta_r);
  // report.json records the same values, with their standard errors.
  std::ifstream report_file(out.path() / "report.json");
  const auto effects = nlohmann::json::parse(report_file).at("effects");
  EXPECT_EQ(effects.at("shear_softening.delta_soft").at("value").get<double>(), delta_soft);
  EXPECT_EQ(effects.at("crush_restiffening.drop").at("value").get<double>(), drop);
  EXPECT_EQ(effects.at("crush_restiffening.delta_r").at("value").get<double>(), delta_r);
  for (const auto& [name, entry] : effects.items()) EXPECT_GT(entry.at("stderr").get<double>(), 0.0) << name;
  // The extended law runs in rodtest as it is.
  EXPECT_EQ(run_bondlab("rodtest --suite paper --law " + (out.path() / "law.toml").string()).status, 0);
  EXPECT_EQ(run_bondlab("calibrate " + kDataDir + "paper_like_synthetic.csv --effects nope").status, 2);
}

}  // namespace
}  // namespace bondlab::testing
