// calibrate --triaxial and synth --kind triaxial end to end, at 200 discs and 2 % axial strain:
// measured-like curves from a hidden specimen (its own seed, hidden R_tb and μ), the fit recovers
// R_tb and μ within its 95 % intervals; a fit killed (SIGKILL) in the middle of a generation and
// resumed gives the same result as the uninterrupted one; a failed run inside a generation makes a
// failed candidate and the fit goes on; bad input is refused (exit 2) naming the file or the key,
// and leaves nothing behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/run_logged.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::testing::run_bondlab;
using bondlab::testing::ScratchDirectory;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The specimens: 200 discs, two replicate samples (seeds 3 and 4) for every candidate.
fs::path write_campaign(const fs::path& dir, const std::string& extra = "") {
  const auto file = dir / "specimens.toml";
  std::ofstream(file) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                      << "/data/dem/paper.toml\"\n"
                         "set = [\"sample.n_discs=200\", \"sample.width=0.08\", \"preparation.layers=2\"]\n"
                         "seeds = [3, 4]\n[run]\nrtb = \"1kN\"\nset = [\"biaxial.max_axial_strain=0.02\"]\n"
                      << extra;
  return file;
}

const std::string kFree = " --free rtb=0.3kN:3.5kN --free contact.mu=0.2:0.8";
const std::string kSearch = " --generations 3 --population 5 --seed 2 --jobs 2 --no-progress --no-plots";

std::string calibrate(const fs::path& measured, const fs::path& campaign, const fs::path& out) {
  return "calibrate --triaxial " + measured.string() + " --campaign " + campaign.string() + kFree +
         " --out " + out.string() + kSearch;
}

TEST(SpecimenCalibration, RecoversHiddenParametersAndResumesAfterAKill) {
  const ScratchDirectory work("specimen_fit");
  const auto campaign = write_campaign(work.path());
  const auto measured = work.path() / "measured.csv";
  // The hidden specimen: seed 101 (no fit uses it), R_tb 1.4 kN, μ 0.4, at two confining stresses.
  auto synth = run_bondlab(
      "synth --kind triaxial --campaign " + campaign.string() +
      " --sigma3 50kPa 150kPa --set rtb=1.4kN --set contact.mu=0.4 --seed 101 --points 40 --out " +
      measured.string());
  ASSERT_EQ(synth.status, 0) << synth.out;
  ASSERT_TRUE(fs::exists(measured.string() + ".truth.json"));
  const auto refused = run_bondlab("synth --kind triaxial --campaign " + campaign.string() +
                                   " --sigma3 50kPa --seed 3 --out " + (work.path() / "x.csv").string());
  EXPECT_EQ(refused.status, 2) << refused.out;
  EXPECT_NE(refused.out.find("replicate seeds"), std::string::npos) << refused.out;

  const auto ref = work.path() / "ref";
  const auto fit = run_bondlab(calibrate(measured, campaign, ref));
  ASSERT_EQ(fit.status, 0) << fit.out;
  const auto report = nlohmann::json::parse(read(ref / "report.json"));
  // At 200 discs the replicate samples' q differ by some 20-30 % (the noise model's s_rep): the
  // intervals are wide, and they must hold the hidden values. The recovery with narrow intervals is
  // scripts/specimen_walkthrough.sh's, at more discs (docs/specimen.md).
  const std::map<std::string, double> truth{{"rtb", 1400.0}, {"contact.mu", 0.4}};
  for (const auto& [key, value] : truth) {
    const auto& p = report.at("parameters").at(key);
    const double low = p.at("ci95")[0], high = p.at("ci95")[1];
    EXPECT_LE(low, value) << key << " " << p.dump();
    EXPECT_GE(high, value) << key << " " << p.dump();
    EXPECT_DOUBLE_EQ(p.at("estimate").get<double>(), p.at("value").get<double>());  // as the rod report
  }
  // The fitted curves are nearer the measured ones than the box centre's (the objective falls). The
  // centre is off the hidden R_tb (1.9 kN against 1.4): at 200 discs an objective at the hidden
  // values is within the replicates' scatter of one a few percent off them.
  EXPECT_LT(report.at("objective").at("fitted").get<double>(),
            report.at("objective").at("start").get<double>())
      << report.at("objective").dump();
  for (const auto* file : {"law.toml", "fitted_campaign.toml", "history.csv", "rmse_segments.csv",
                           "curves.csv", ".bondlab-complete"})
    EXPECT_TRUE(fs::exists(ref / file)) << file;
  EXPECT_NE(read(ref / "rmse_segments.csv").find("fitted,50000,peak,"), std::string::npos);

  // Killed with SIGKILL inside generation 2, halfway through its run 4 (seed 3, candidate 2, the
  // first σ3; the step from the reference's series), then resumed: the same fit.
  std::istringstream series(
      read(ref / "generations" / "002" / "runs" / "candidate-2_sigma3-50000Pa_seed-3" / "series.csv"));
  std::string line, first, last;
  std::getline(series, line);
  std::getline(series, first);
  while (std::getline(series, line))
    if (!line.empty()) last = line;
  const long long kill_step =
      (std::stoll(first.substr(0, first.find(','))) + std::stoll(last.substr(0, last.find(',')))) / 2;
  const auto killed = work.path() / "killed";
  const auto kill =
      run_bondlab(calibrate(measured, campaign, killed) +
                  " --kill-generation 2 --kill-run 4 --kill-at-step " + std::to_string(kill_step));
  EXPECT_NE(kill.status, 0) << kill.out;
  EXPECT_FALSE(fs::exists(killed / "report.json"));
  EXPECT_TRUE(fs::exists(killed / "generations" / "001" / "evaluations.json"));
  EXPECT_FALSE(fs::exists(killed / "generations" / "002" / "evaluations.json"));
  const auto resumed = run_bondlab(calibrate(measured, campaign, killed));
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("(read back) generation   1"), std::string::npos) << resumed.out;
  EXPECT_EQ(read(killed / "history.csv"), read(ref / "history.csv"));
  const auto again = nlohmann::json::parse(read(killed / "report.json"));
  EXPECT_EQ(again.at("parameters"), report.at("parameters"));
}

TEST(SpecimenCalibration, AFailedRunMakesAFailedCandidateAndTheFitGoesOn) {
  const ScratchDirectory work("specimen_failed");
  const auto campaign = write_campaign(work.path());
  const auto measured = work.path() / "measured.csv";
  std::ofstream(measured)
      << "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n"
         "50,0.002,40,-0.0005\n50,0.005,70,-0.0004\n50,0.01,80,0.0005\n50,0.02,75,0.003\n"
         "150,0.002,90,-0.0008\n150,0.005,160,-0.0007\n150,0.01,190,0.0\n150,0.02,180,0.002\n";
  // These samples consolidate in 700 to 1000 steps: candidates allowed fewer fail, the box centre
  // (1210 steps) runs.
  const auto out = work.path() / "fit";
  const auto fit =
      run_bondlab("calibrate --triaxial " + measured.string() + " --campaign " + campaign.string() +
                  " --free contact.mu=0.3:0.6 --free equilibrium.max_steps=20:2400 --out " + out.string() +
                  " --generations 0 --population 8 --seed 5 --jobs 2 --no-progress --no-plots");
  ASSERT_EQ(fit.status, 0) << fit.out;
  const auto report = nlohmann::json::parse(read(out / "report.json"));
  const auto& failed = report.at("search").at("failed_candidates");
  ASSERT_FALSE(failed.empty()) << fit.out;
  for (const auto& f : failed) {
    EXPECT_LT(f.at("parameters").at("equilibrium.max_steps").get<double>(), 1210.0) << f.dump();
    EXPECT_NE(f.at("reason").get<std::string>().find("equilibrium"), std::string::npos) << f.dump();
  }
  EXPECT_NE(fit.out.find("failed candidate"), std::string::npos) << fit.out;
  EXPECT_NE(read(out / "history.csv").find(",failed,"), std::string::npos);
}

struct BadInput {
  std::string what, measured, campaign_extra, free;
  std::vector<std::string> expected;
};

TEST(SpecimenCalibration, BadInputIsRefusedNamingTheFileOrTheKey) {
  const ScratchDirectory work("specimen_bad");
  const std::string good =
      "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n50,0.001,20,0\n50,0.002,30,0\n50,0.003,35,0\n"
      "150,0.001,50,0\n150,0.002,80,0\n150,0.003,90,0\n";
  const std::vector<BadInput> cases{
      {"no sigma3 column",
       "axial_strain,q_kPa,volumetric_strain\n0.001,20,0\n",
       "",
       kFree,
       {"measured.csv:1:", "missing column sigma3"}},
      {"strain backwards",
       "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n50,0.002,20,0\n50,0.001,30,0\n",
       "",
       kFree,
       {"measured.csv:3:", "backwards"}},
      {"NaN",
       "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n50,0.001,nan,0\n",
       "",
       kFree,
       {"measured.csv:2:", "finite number"}},
      {"unknown key", good, "", " --free contact.muu=0.2:0.8", {"--free contact.muu", "unknown"}},
      {"LO >= HI", good, "", " --free contact.mu=0.8:0.2", {"--free contact.mu", "must be below"}},
      {"sigma3 axis",
       good,
       "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"100kPa\"]\n",
       kFree,
       {"specimens.toml:9:", "does not match the measured curves"}},
      {"other axis",
       good,
       "[[axis]]\nkey = \"dem.local_damping\"\nvalues = [0.5, 0.7]\n",
       kFree,
       {"specimens.toml:9:", "varies only sigma3"}},
      {"one sigma3",
       "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n50,0.001,20,0\n50,0.002,30,0\n50,0.003,35,0\n",
       "",
       kFree,
       {"measured.csv", "rtb, contact.mu cannot be identified"}},
  };
  for (const auto& c : cases) {
    const auto dir = work.path() / std::to_string(&c - &cases.front());
    fs::create_directories(dir);
    const auto campaign = write_campaign(dir, c.campaign_extra);
    std::ofstream(dir / "measured.csv") << c.measured;
    const auto out = dir / "out";
    const auto r = run_bondlab("calibrate --triaxial " + (dir / "measured.csv").string() + " --campaign " +
                               campaign.string() + c.free + " --out " + out.string() + kSearch);
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.out;
    for (const auto& text : c.expected)
      EXPECT_NE(r.out.find(text), std::string::npos) << c.what << ": " << text << " in " << r.out;
    EXPECT_FALSE(fs::exists(out)) << c.what << ": bad input left " << out;
  }
}

}  // namespace
