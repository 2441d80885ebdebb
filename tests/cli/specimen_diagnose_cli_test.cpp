// diagnose --triaxial end to end at 200 discs and 2.5 % axial strain, two σ3 and two replicate
// samples, with the smallest searches (population 5, generation 0 alone for the base fit and the
// candidate's): an effect hidden in the measured-like
// curves whose signature exceeds the specimen scatter is named, with the error falling; on curves made
// by the base law no effect is named; a rerun reads every fit back; bad input is refused (exit 2)
// naming the option or the key, before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_logged.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::testing::run_bondlab;
using bondlab::testing::ScratchDirectory;

fs::path write_campaign(const fs::path& dir) {
  const auto file = dir / "specimens.toml";
  std::ofstream(file) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                      << "/data/dem/paper.toml\"\n"
                         "set = [\"sample.n_discs=200\", \"sample.width=0.08\", \"preparation.layers=2\"]\n"
                         "seeds = [3, 4]\n[run]\nrtb = \"1kN\"\nset = [\"biaxial.max_axial_strain=0.025\"]\n";
  return file;
}

// The hidden specimen: seed 101 (no fit uses it), R_tb 1 kN, μ 0.4, and bond rolling with
// k_r = 8000 N·m/rad: intact bonds that resist rolling stiffen the specimen and change its dilation
// far beyond the scatter between 200-disc specimens, which R_tb and μ cannot make up for. (At this
// size rolling friction's signature stays within that scatter, and residual cohesion at its hidden
// value fits worse than without it: its pre-peak dilation scatters more between specimens than the
// noise model, estimated without it, allows.)
const std::string kHidden = " --effect bond_rolling.k_r=8000";
const std::string kCandidate = " --effects bond_rolling --candidate-range effects.bond_rolling.k_r=0:8000";
const std::string kBase = " --free rtb=0.7kN:1.4kN --free contact.mu=0.3:0.5";
// Generation 0 alone for both fits: 5 + 5 candidates, 40 DEM runs of 200 discs, of which the
// candidate's start point (4 runs) is the base fit's best.
const std::string kSearch =
    " --generations 0 --candidate-generations 0 --population 5 --seed 1 --jobs 2 --no-progress";

fs::path synthesise(const fs::path& campaign, const fs::path& out, const std::string& hidden) {
  const auto r = run_bondlab("synth --kind triaxial --campaign " + campaign.string() +
                             " --sigma3 50kPa 150kPa --set rtb=1kN --set contact.mu=0.4" + hidden +
                             " --seed 101 --points 25 --jobs 2 --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.out;
  return out;
}

std::string diagnose(const fs::path& measured, const fs::path& campaign, const fs::path& out) {
  return "diagnose --triaxial " + measured.string() + " --campaign " + campaign.string() + kBase +
         kCandidate + " --out " + out.string() + kSearch;
}

nlohmann::json report_of(const fs::path& out) {
  std::ifstream in(out / "report.json");
  return nlohmann::json::parse(in);
}

// Each of the two end-to-end tests makes 2 + 9 × 4 DEM runs of 200 discs: about two minutes of CPU.
TEST(SpecimenDiagnosis, NamesAHiddenEffectBeyondTheScatter) {
  const ScratchDirectory work("specimen_diagnose_hidden");
  const auto campaign = write_campaign(work.path());
  const auto hidden = synthesise(campaign, work.path() / "hidden.csv", kHidden);
  const auto found = run_bondlab(diagnose(hidden, campaign, work.path() / "hidden"));
  ASSERT_EQ(found.status, 0) << found.out;
  const auto h = report_of(work.path() / "hidden");
  EXPECT_EQ(h["verdict"]["missing_effects"], nlohmann::json::array({"bond_rolling"})) << found.out;
  EXPECT_NE(h["verdict"]["text"].get<std::string>().find("the error falls from"), std::string::npos);
  ASSERT_FALSE(h["candidates"].empty());
  EXPECT_LT(h["candidates"][0]["delta_bic"].get<double>(), -6.0);
  EXPECT_TRUE(h["candidates"][0]["identifiable"].get<bool>());
  EXPECT_LT(h["final"]["objective"].get<double>(), h["base"]["objective"].get<double>());
  EXPECT_EQ(h["base"]["features"].size(), 2U * 8U);  // eight features per σ3
}

TEST(SpecimenDiagnosis, NamesNoEffectOnBaseLawDataAndReadsItsFitsBack) {
  const ScratchDirectory work("specimen_diagnose_plain");
  const auto campaign = write_campaign(work.path());
  const auto plain = synthesise(campaign, work.path() / "plain.csv", "");
  const auto none = run_bondlab(diagnose(plain, campaign, work.path() / "plain"));
  ASSERT_EQ(none.status, 0) << none.out;
  const auto p = report_of(work.path() / "plain");
  EXPECT_TRUE(p["verdict"]["missing_effects"].empty()) << none.out;
  EXPECT_EQ(p["verdict"]["text"].get<std::string>().rfind("No missing effect", 0), 0U);

  // The candidate's fit starts at the base fit's best with the effect off, which is the base fit's
  // best: its runs are taken from there (4 of the 40 not run), so its objective is the base's to
  // the bit and the effect cannot look worse than no effect by the runs' scatter.
  EXPECT_EQ(p["dem_runs"].get<int>(), 36);
  const auto generation0 = [&](const std::string& fit) {
    std::ifstream in(work.path() / "plain" / "fits" / fit / "generations" / "000" / "evaluations.json");
    return nlohmann::json::parse(in)["candidates"];
  };
  const auto base0 = generation0("base"), candidate0 = generation0("bond_rolling");
  double best = base0[0]["fitness"];
  std::size_t best_index = 0;
  for (std::size_t k = 1; k < base0.size(); ++k)
    if (base0[k]["fitness"].get<double>() < best) best = base0[k]["fitness"], best_index = k;
  EXPECT_EQ(candidate0[0]["fitness"].get<double>(), best);
  EXPECT_EQ(candidate0[0]["fitness"].get<double>(), p["base"]["objective"].get<double>());
  const auto run = fs::path("runs") / "candidate-0_sigma3-150000Pa_seed-4";
  const auto taken = work.path() / "plain" / "fits" / "bond_rolling" / "generations" / "000" / run;
  std::ifstream marker_file(taken / "campaign_run.json");
  const auto marker = nlohmann::json::parse(marker_file);
  EXPECT_EQ(marker["status"], "done");
  ASSERT_TRUE(marker.contains("reused_from")) << marker.dump();
  const std::string from = marker["reused_from"];
  EXPECT_NE(from.find("candidate-" + std::to_string(best_index) + "_sigma3-150000Pa_seed-4"),
            std::string::npos)
      << from;
  EXPECT_NE(from.find("fits/base/generations/000"), std::string::npos) << from;
  const auto text = [](const fs::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(text(taken / "series.csv"), text(fs::path(from) / "series.csv"));
  EXPECT_FALSE(text(taken / "series.csv").empty());

  // Rerun into the same directory: every generation is read back, the verdict the same.
  fs::remove(work.path() / "plain" / "report.json");
  const auto again = run_bondlab(diagnose(plain, campaign, work.path() / "plain"));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("(read back)"), std::string::npos);
  EXPECT_EQ(report_of(work.path() / "plain")["verdict"], p["verdict"]);
}

TEST(SpecimenDiagnosis, BadInputIsRefusedNamingTheOptionOrKey) {
  const ScratchDirectory work("specimen_diagnose_bad");
  const auto campaign = write_campaign(work.path());
  const auto measured = work.path() / "measured.csv";
  std::ofstream(measured) << "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n50,0.001,20,0\n50,0.002,30,0\n"
                             "50,0.003,35,0\n150,0.001,50,0\n150,0.002,80,0\n150,0.003,90,0\n";
  const auto out = work.path() / "out";
  const std::string head = "diagnose --triaxial " + measured.string();
  const std::string with_campaign = head + " --campaign " + campaign.string();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {head + kBase + " --out " + out.string(), {"--campaign"}},
      {with_campaign + " --out " + out.string(), {"--free"}},
      {with_campaign + kBase + " --effects no_such_effect --out " + out.string(),
       {"no_such_effect", "unknown"}},
      {with_campaign + kBase +
           " --effects rolling_friction --candidate-range effects.rolling_friction.mu_r=0:5 --out " +
           out.string(),
       {"--candidate-range effects.rolling_friction.mu_r", "bounds"}},
      {with_campaign + kBase +
           " --free effects.residual_cohesion.c_r=0:100 --effects residual_cohesion --out " + out.string(),
       {"--free effects.residual_cohesion.c_r", "candidate"}},
  };
  for (const auto& [command, expected] : cases) {
    const auto r = run_bondlab(command);
    EXPECT_EQ(r.status, 2) << command << ": " << r.out;
    for (const auto& text : expected)
      EXPECT_NE(r.out.find(text), std::string::npos) << text << " in " << r.out;
    EXPECT_FALSE(fs::exists(out)) << command;
  }
}

}  // namespace
