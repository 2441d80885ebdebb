// The paper's six findings as checks (apps/campaign_trends.cpp) on synthetic campaigns: a campaign
// that behaves as the paper says passes all six; each departure fails its trend, which names it.
#include "bondlab/campaign/trends.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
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

// The paper-like campaign on `n` replicate specimens: each run of the single-specimen campaign n
// times, the seeds' strengths spread by `spread` (relative, −1, 0, +1 per seed for three), so the
// means are those of the single specimen.
struct Replicates {
  Campaign one;
  Plan plan;
  std::vector<RunRow> rows;
  std::vector<FamilyFit> fits;
  explicit Replicates(double spread = 0.02, std::size_t n = 3) {
    plan = one.plan;
    plan.seeds.clear();
    for (std::size_t seed = 0; seed < n; ++seed) plan.seeds.push_back(seed + 1);
    plan.runs.clear();
    const double middle = 0.5 * static_cast<double>(n - 1);
    for (std::size_t seed = 0; seed < n; ++seed)
      for (const auto& run : one.plan.runs) {
        RunSpec r = run;
        r.index = plan.runs.size();
        r.seed_index = seed;
        r.name = run.name + "-seed" + std::to_string(seed + 1);
        plan.runs.push_back(r);
      }
    for (std::size_t k = 0; k < plan.runs.size(); ++k) {
      const double f = 1.0 + spread * (static_cast<double>(k / one.plan.runs.size()) - middle);
      RunRow row = one.rows[k % one.plan.runs.size()];
      row.spec = &plan.runs[k];
      row.scalars.peak_q *= f;
      row.scalars.residual_q *= f;
      rows.push_back(row);
    }
    for (std::size_t seed = 0; seed < n; ++seed)
      for (auto fit : one.fits) {
        fit.family.seed_index = seed;
        fit.peak.c *= 1.0 + spread * (static_cast<double>(seed) - middle);
        fits.push_back(fit);
      }
  }
  RunRow& row(std::size_t seed, std::size_t run) { return rows[seed * one.plan.runs.size() + run]; }
  nlohmann::json trends() const { return evaluate_trends(plan, rows, fits); }
};

const nlohmann::json& trend_of(const nlohmann::json& trends, const std::string& id) {
  for (const auto& t : trends)
    if (t["id"] == id) return t;
  throw std::runtime_error("no trend " + id);
}

TEST(CampaignTrends, ReplicatesReportMeanSdAndCount) {
  const auto trends = Replicates(0.02).trends();
  for (const auto& t : trends) EXPECT_EQ(t["pass"], true) << t.dump(1);
  const auto& p = trend_of(trends, "T3")["numbers"][0];  // R_tb 0, sigma3 50 kPa: peak 25 kPa ± 2 %
  EXPECT_EQ(p["n"], 3);
  EXPECT_NEAR(p["peak_q_Pa"].get<double>(), 25e3, 1e-6);
  EXPECT_NEAR(p["peak_q_sd_Pa"].get<double>(), 0.02 * 25e3, 1e-6);  // values −2 %, 0, +2 %: sd 2 %
  const auto& c = trend_of(trends, "T6")["numbers"][1];             // R_tb 1 kN: c 41 kPa ± 2 %
  EXPECT_EQ(c["n"], 3);
  EXPECT_NEAR(c["c_sd_Pa"].get<double>(), 0.02 * 41e3, 1e-6);
}

// One replicate contradicts a finding, the mean does not: the finding holds.
TEST(CampaignTrends, PassesOnTheMeanThoughOneReplicateFails) {
  Replicates r;
  // The unbonded run at 50 kPa (run 0) of seed 2 dilates a little; the others contract (−0.1 %).
  r.row(1, 0).scalars.final_volumetric_strain = 0.0003;
  const auto trends = r.trends();
  const auto& t1 = trend_of(trends, "T1");
  EXPECT_EQ(t1["pass"], true) << t1.dump(1);
  EXPECT_TRUE(t1["within_scatter"].empty()) << t1.dump(1);  // the mean still contracts
  // The same seed judged alone fails T1.
  Campaign single;
  single.rows[0].scalars.final_volumetric_strain = 0.0003;
  EXPECT_EQ(trend_of(single.trends(), "T1")["pass"], false);
}

// The means contradict a finding, but by less than the replicate scatter: it is not failed, and
// the contradiction is listed with the scatter it lies within.
TEST(CampaignTrends, AContradictionWithinTheScatterIsListedNotFailed) {
  Replicates r(0.0);
  // Unbonded, 50 kPa: final eps_v +0.05 %, −0.25 %, +0.35 % over the seeds: mean +0.05 % (> 0),
  // sd 0.3 %, standard error 0.17 %: within two standard errors of contracting.
  r.row(0, 0).scalars.final_volumetric_strain = 0.0005;
  r.row(1, 0).scalars.final_volumetric_strain = -0.0025;
  r.row(2, 0).scalars.final_volumetric_strain = 0.0035;
  const auto trends = r.trends();
  const auto& t1 = trend_of(trends, "T1");
  EXPECT_EQ(t1["pass"], true) << t1.dump(1);
  EXPECT_TRUE(t1["failed_checks"].empty());
  ASSERT_EQ(t1["within_scatter"].size(), 1u) << t1.dump(1);
  EXPECT_NE(t1["within_scatter"][0].get<std::string>().find("no net contraction"), std::string::npos);
  EXPECT_NE(t1["within_scatter"][0].get<std::string>().find("(n = 3)"), std::string::npos);
}

// The reverse: one replicate satisfies a finding, the mean contradicts it beyond the scatter. (With
// three replicates one that satisfies it always keeps the mean within two standard errors; five.)
TEST(CampaignTrends, FailsOnTheMeanBeyondTheScatterThoughOneReplicatePasses) {
  Replicates r(0.0, 5);
  // Bonded residual at 1 kN, 100 kPa (run 4) 35 % above the unbonded peak on four seeds, 10 % on
  // seed 3 (within T4's 15 %): mean 30 %, sd 11.2 %, standard error 5 % of the peak, so the mean
  // lies 15 % beyond the tolerance, three standard errors.
  const double unbonded = r.row(0, 3).scalars.peak_q;
  for (std::size_t seed = 0; seed < 5; ++seed) r.row(seed, 4).scalars.residual_q = 1.35 * unbonded;
  r.row(2, 4).scalars.residual_q = 1.10 * unbonded;
  const auto trends = r.trends();
  const auto& t4 = trend_of(trends, "T4");
  EXPECT_EQ(t4["pass"], false) << t4.dump(1);
  ASSERT_FALSE(t4["failed_checks"].empty());
  EXPECT_NE(t4["failed_checks"][0].get<std::string>().find("R_tb 1kN, sigma3 100kPa"), std::string::npos);
  // Seed 3 alone passes T4.
  Campaign single;
  single.rows[4].scalars.residual_q = 1.10 * unbonded;
  EXPECT_EQ(trend_of(single.trends(), "T4")["pass"], true);
}

}  // namespace
