// End to end: bondlab prepare / biaxial, kill + --resume, bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/run_logged.hpp"

namespace {

namespace fs = std::filesystem;

// One directory per test process: CTest runs each test case as its own process, several at once,
// and a shared directory would be wiped by one case's set-up while another uses it.
const fs::path kWork =
    fs::path(BONDLAB_BINARY_DIR) / "tests" / "dem" / ("cli_work." + std::to_string(::getpid()));

using bondlab::testing::Outcome;

Outcome run(const std::string& arguments) { return bondlab::testing::run_bondlab(arguments, kWork); }

std::string read(const fs::path& p) { return bondlab::testing::read_file(p); }

const std::string kSmall = std::string("--config ") + BONDLAB_SOURCE_DIR +
                           "/data/dem/paper.toml --set sample.n_discs=200 --set sample.width=0.08 "
                           "--set preparation.layers=2";

class DemCli : public bondlab::testing::WorkDirectorySuite<kWork> {};

TEST_F(DemCli, ResumeAfterKillMatchesTheUninterruptedRun) {
  const fs::path sample = kWork / "resume_sample.h5";
  auto o = run("prepare " + kSmall + " --out " + sample.string());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string test =
      "biaxial --sample " + sample.string() +
      " --sigma3 100kPa --rtb 1kN --no-plots --no-progress --set biaxial.max_axial_strain=0.01 "
      "--set biaxial.checkpoint_every=1000 --set biaxial.snapshot_every=0.004";
  o = run(test + " --out " + (kWork / "whole").string());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string whole = read(kWork / "whole" / "series.csv");
  ASSERT_GT(whole.size(), 100u);
  // Kill between two checkpoints, during the shearing: halfway through the recorded steps.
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
  o = run(test + " --out " + dir.string() + " --kill-at-step " + std::to_string(kill));
  EXPECT_EQ(o.status, 128 + SIGKILL) << o.out;
  EXPECT_TRUE(fs::exists(dir / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(dir / "series.csv"));
  o = run(test + " --out " + dir.string() + " --resume");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(read(dir / "series.csv"), whole);
  EXPECT_TRUE(fs::exists(dir / "results.h5"));
  EXPECT_TRUE(fs::exists(dir / "results.xdmf"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint.h5"));
  EXPECT_NE(read(dir / "summary.json").find("paper-dem"), std::string::npos);
}

TEST_F(DemCli, BadInputIsExitCodeTwoAndLeavesNothingBehind) {
  const fs::path out = kWork / "never.h5";
  auto o = run("prepare --set sample.colour=red --out " + out.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("sample.colour"), std::string::npos) << o.out;
  o = run("prepare --set dem.time_step=1e-3 --set sample.n_discs=20 --set sample.width=0.05 --out " +
          out.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("critical time step"), std::string::npos) << o.out;
  const fs::path bad = kWork / "bad.toml";
  std::ofstream(bad) << "[sample]\nn_discs = \"many\"\n";
  o = run("prepare --config " + bad.string() + " --out " + out.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("bad.toml:2"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(out));
  const fs::path not_sample = kWork / "not_a_sample.h5";
  std::ofstream(not_sample) << "hello\n";
  o = run("biaxial --sample " + not_sample.string() + " --rtb 1kN --out " + (kWork / "nothing").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("not a bondlab sample"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(kWork / "nothing"));
}

TEST_F(DemCli, LawFileAndEnvelopeFromAreRecorded) {
  const fs::path sample = kWork / "law_sample.h5";
  auto o =
      run("prepare " + kSmall + " --set sample.n_discs=100 --set sample.width=0.06 --out " + sample.string());
  ASSERT_EQ(o.status, 0) << o.out;
  const fs::path rod = kWork / "rod_law.toml";  // the paper's Eq. 1 rod law, written by hand
  std::ofstream(rod) << "format = \"bondlab-law/1\"\nname = \"rod\"\n[parameters]\nk_t_N_per_m = 8.0e7\n"
                        "k_c_N_per_m = 2.1e8\nk_s_N_per_m = 6.0e7\nR_tb_N = 2100.0\nR_cb_N = 64000.0\n"
                        "R_s0_N = 3500.0\nm = 1.0\nn = 0.216\nmu = 0.2\n";
  const std::string test = "biaxial --sample " + sample.string() +
                           " --sigma3 50kPa --no-plots --no-progress --set biaxial.max_axial_strain=0.002";
  o = run(test + " --rtb 1kN --envelope-from " + rod.string() + " --out " + (kWork / "envelope").string());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string envelope = read(kWork / "envelope" / "summary.json");
  EXPECT_NE(envelope.find("envelope shape from"), std::string::npos) << envelope;
  EXPECT_NE(envelope.find("R_s0_N = 1666.66"), std::string::npos) << envelope;       // (3.5/2.1)·1 kN
  EXPECT_NE(envelope.find("k_t_N_per_m = 1.5e+08"), std::string::npos) << envelope;  // the DEM's stiffness
  EXPECT_NE(envelope.find("mu = 0.5"), std::string::npos) << envelope;
  o = run(test + " --law " + rod.string() + " --out " + (kWork / "lawfile").string());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string as_written = read(kWork / "lawfile" / "summary.json");
  EXPECT_NE(as_written.find("law file"), std::string::npos) << as_written;
  EXPECT_NE(as_written.find("k_t_N_per_m = 8e+07"), std::string::npos) << as_written;
  EXPECT_NE(as_written.find("R_tb_N = 2100.0"), std::string::npos) << as_written;
  o = run(test + " --out " + (kWork / "nolaw").string());  // neither --rtb nor --law
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("--rtb is required"), std::string::npos) << o.out;
}

TEST_F(DemCli, ConvergenceCheckRunsTheHalvedProtocolAndRecordsTheChanges) {
  const fs::path sample = kWork / "check_sample.h5";
  auto o = run("prepare " + kSmall + " --out " + sample.string());
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string test =
      "biaxial --sample " + sample.string() +
      " --sigma3 100kPa --rtb 1kN --no-plots --no-progress --set biaxial.max_axial_strain=0.006";
  const fs::path dir = kWork / "checked";
  o = run(test + " --check-convergence damping,time_step --out " + dir.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("convergence check: the test again with dem.local_damping=0.35"), std::string::npos)
      << o.out;
  EXPECT_TRUE(fs::exists(dir / "series_half_damping.csv"));
  EXPECT_TRUE(fs::exists(dir / "series_half_time_step.csv"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint_half_damping.h5"));
  const auto summary = nlohmann::json::parse(read(dir / "summary.json"));
  const auto& check = summary.at("convergence");
  const auto& half = check.at("halvings").at("half_damping");
  EXPECT_EQ(half.at("settings").at(0), "dem.local_damping=0.35");
  EXPECT_DOUBLE_EQ(half.at("peak_q_change").get<double>(),
                   half.at("peak_q_Pa").get<double>() / summary.at("peak_q_Pa").get<double>() - 1.0);
  EXPECT_TRUE(half.contains("beyond_tolerance_and_scatter"));  // half the time step gives the scatter
  EXPECT_FALSE(check.at("halvings").at("half_time_step").contains("beyond_tolerance_and_scatter"));
  bool all = true;
  for (const auto& [name, h] : check.at("halvings").items()) all &= h.at("within_tolerance").get<bool>();
  EXPECT_EQ(check.at("converged").get<bool>(), all);
  EXPECT_TRUE(summary.at("definitions").contains("convergence"));

  // The check's halved run is the test run with that setting: the same figures, to the bit.
  o = run(test + " --set dem.local_damping=0.35 --out " + (kWork / "halved").string());
  ASSERT_EQ(o.status, 0) << o.out;
  const auto halved = nlohmann::json::parse(read(kWork / "halved" / "summary.json"));
  EXPECT_EQ(half.at("peak_q_Pa").get<double>(), halved.at("peak_q_Pa").get<double>());
  EXPECT_EQ(half.at("residual_q_Pa").get<double>(), halved.at("residual_q_Pa").get<double>());
  EXPECT_EQ(read(dir / "series_half_damping.csv"), read(kWork / "halved" / "series.csv"));

  o = run(test + " --check-convergence damping,viscosity --out " + (kWork / "badcheck").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("--check-convergence"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("viscosity"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(kWork / "badcheck"));
}

}  // namespace
