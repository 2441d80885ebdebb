// The paper's six findings as checks (apps/campaign_trends.cpp) on synthetic campaigns: a campaign
// that behaves as the paper says passes all six; each departure fails its trend, which names it.
#include "bondlab/campaign/trends.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using namespace bondlab::campaign;

// R_tb = 0, 1, 2 kN x sigma3 = 50, 100, 200 kPa.
Plan paper_plan() {
  Plan plan;
  Axis rtb{"rtb", "rtb", "rtb_N", {{"0kN", 0.0, {}, {}}, {"1kN", 1e3, {}, {}}, {"2kN", 2e3, {}, {}}}, {}};
  Axis s3{"biaxial.sigma3",
          "sigma3",
          "sigma3_Pa",
          {{"50kPa", 50e3, {}, {}}, {"100kPa", 100e3, {}, {}}, {"200kPa", 200e3, {}, {}}},
          {}};
  plan.axes = {s3, rtb};
  plan.seeds = {1};
  for (std::size_t s = 0; s < 3; ++s)
    for (std::size_t r = 0; r < 3; ++r) {
      RunSpec run;
      run.index = plan.runs.size();
      run.values = {s, r};
      run.name = "run" + std::to_string(run.index);
      plan.runs.push_back(run);
    }
  return plan;
}

// Scalars as the paper describes them: peak rises with R_tb and sigma3, bonded runs soften to the
// unbonded peak, dilation rises with R_tb and falls with sigma3; envelopes with c rising far more
// than phi.
struct Campaign {
  Plan plan = paper_plan();
  std::vector<RunRow> rows;
  std::vector<FamilyFit> fits;
  Campaign() {
    for (const auto& run : plan.runs) {
      const double s3 = plan.axes[0].values[run.values[0]].si;
      const double rtb = plan.axes[1].values[run.values[1]].si;
      RunRow row;
      row.spec = &run;
      row.ok = true;
      const double unbonded_peak = 0.5 * s3;
      row.scalars.peak_q = unbonded_peak + 30.0 * rtb * (1.0 + s3 / 400e3);
      row.scalars.residual_q = rtb > 0.0 ? unbonded_peak * (1.0 + 0.02 * rtb / 1e3) : unbonded_peak;
      row.scalars.min_volumetric_strain = -0.002 * (1.0 + s3 / 100e3);
      row.scalars.final_volumetric_strain =
          rtb > 0.0 ? 0.01 * rtb / 1e3 - 0.01 * s3 / 200e3 + 0.004 : -0.001 - s3 / 1e8;
      rows.push_back(row);
    }
    for (std::size_t r = 0; r < 3; ++r) {
      FamilyFit fit;
      fit.family.values = {0, r};
      fit.peak.valid = true;
      fit.peak.c = 1e3 + 40e3 * static_cast<double>(r);
      fit.peak.phi_deg = 20.0 + 1.0 * static_cast<double>(r);
      fits.push_back(fit);
    }
  }
  nlohmann::json trends() const { return evaluate_trends(plan, rows, fits); }
};

void expect_only_failing(const nlohmann::json& trends, const std::string& id, const std::string& mention) {
  ASSERT_EQ(trends.size(), 6u);
  for (const auto& t : trends) {
    if (t["id"] == id) {
      EXPECT_EQ(t["pass"], false) << t.dump(1);
      ASSERT_FALSE(t["failed_checks"].empty());
      EXPECT_NE(t["failed_checks"][0].get<std::string>().find(mention), std::string::npos) << t.dump(1);
    } else {
      EXPECT_EQ(t["pass"], true) << t.dump(1);
    }
  }
}

TEST(CampaignTrends, APaperLikeCampaignPassesAllSix) {
  const auto trends = Campaign().trends();
  ASSERT_EQ(trends.size(), 6u);
  for (const auto& t : trends) {
    EXPECT_EQ(t["pass"], true) << t.dump(1);
    EXPECT_TRUE(t["failed_checks"].empty());
    EXPECT_FALSE(t["numbers"].empty());
  }
  // T4 rests on the bonded residuals against the unbonded peaks: 2 bonded R_tb x 3 sigma3.
  EXPECT_EQ(trends[3]["numbers"].size(), 6u);
}

TEST(CampaignTrends, EachDepartureFailsItsTrend) {
  {
    Campaign c;  // the unbonded run at 50 kPa dilates a little: T1 (T5's orders still hold)
    c.rows[0].scalars.final_volumetric_strain = 0.0001;
    expect_only_failing(c.trends(), "T1", "no net contraction");
  }
  {
    Campaign c;  // no peak at 2 kN, 200 kPa: peak strength falls below 1 kN's -> T3
    c.rows[8].scalars.peak_q = c.rows[7].scalars.peak_q * 0.99;
    c.rows[8].scalars.residual_q = c.rows[6].scalars.peak_q * 1.01;  // T4 still holds
    const auto trends = c.trends();
    EXPECT_EQ(trends[2]["pass"], false);
    EXPECT_NE(trends[2]["failed_checks"][0].get<std::string>().find("R_tb 2kN, sigma3 200kPa"),
              std::string::npos)
        << trends[2].dump(1);
  }
  {
    Campaign c;  // a bonded residual far above the unbonded peak: T4
    c.rows[4].scalars.residual_q = c.rows[3].scalars.peak_q * 1.3;  // 1 kN, 100 kPa
    const auto trends = c.trends();
    EXPECT_EQ(trends[3]["pass"], false);
    EXPECT_NE(trends[3]["failed_checks"][0].get<std::string>().find("R_tb 1kN, sigma3 100kPa"),
              std::string::npos);
  }
  {
    Campaign c;  // phi rising as much as c: T6
    for (std::size_t r = 0; r < 3; ++r) c.fits[r].peak.phi_deg = 10.0 + 20.0 * static_cast<double>(r);
    expect_only_failing(c.trends(), "T6", "relative rise of c");
  }
  {
    Campaign c;  // a failed run: nothing that needs it can be decided
    c.rows[4].ok = false;
    const auto trends = c.trends();
    for (const auto& t : trends) {
      if (t["id"] == "T6") continue;  // rests on the envelopes only
      EXPECT_TRUE(t["pass"].is_null()) << t.dump(1);
      EXPECT_NE(t["note"].get<std::string>().find("failed or are missing"), std::string::npos);
    }
  }
  {
    Campaign c;  // no sigma3 axis: undecidable
    c.plan.axes.erase(c.plan.axes.begin());
    for (auto& run : c.plan.runs) run.values.erase(run.values.begin());
    for (const auto& t : c.trends()) EXPECT_TRUE(t["pass"].is_null());
  }
}

}  // namespace
