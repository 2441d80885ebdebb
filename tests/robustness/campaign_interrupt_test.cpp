// A campaign stopped by a signal: the running run writes its checkpoint, the finished ones keep
// their markers, nothing is collected, the exit code is 3 and the printed command completes the
// campaign to the very campaign.csv of an uninterrupted one. Under mpirun -n 2 a rank killed in
// the middle of its run hangs nobody: rank 0 names the run it lost, and a rerun completes it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_logged.hpp"
#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::testing::Background;
using bondlab::testing::Outcome;
using bondlab::testing::read_file;

const fs::path kWork = fs::temp_directory_path() / ("bondlab_campaign_stop." + std::to_string(::getpid()));
const std::string kBondlab = std::string("OMP_NUM_THREADS=1 ") + BONDLAB_EXECUTABLE;

Outcome shell(const std::string& command_line) {
  return bondlab::testing::run_logged(command_line, kWork / "log.txt");
}

// campaign.csv without its wall_time_s column (the one value that depends on the schedule).
std::string without_wall_time(const fs::path& csv) {
  std::istringstream in(read_file(csv));
  std::string out, line;
  long wall = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (wall < 0) wall = std::find(cells.begin(), cells.end(), "wall_time_s") - cells.begin();
    for (long k = 0; k < static_cast<long>(cells.size()); ++k)
      if (k != wall) out += cells[k] + "|";
    out += "\n";
  }
  return out;
}

std::string printed_command(const std::string& output) {
  const std::string lead = "resume with: ";
  const auto at = output.find(lead);
  if (at == std::string::npos) return {};
  return output.substr(at + lead.size(), output.find('\n', at) - at - lead.size());
}

// 200 discs prepared by the campaign, sigma3 x R_tb = 2 x 2, 2 % axial strain.
std::string campaign(const fs::path& out) {
  static const fs::path config = [] {
    const auto path = kWork / "campaign.toml";
    std::ofstream(path) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                        << "/data/dem/paper.toml\"\nset = [\"sample.n_discs=200\", \"sample.width=0.08\", "
                           "\"preparation.layers=2\"]\nseeds = [3]\n[run]\nset = "
                           "[\"biaxial.max_axial_strain=0.02\", \"biaxial.checkpoint_every=1000\"]\n"
                           "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"100kPa\"]\n[[axis]]\nkey = "
                           "\"rtb\"\nvalues = [\"0kN\", \"1kN\"]\n";
    return path;
  }();
  return "campaign --config " + config.string() + " --out " + out.string() + " --no-plots --no-progress";
}

// The uninterrupted campaign, once per test process.
const fs::path& reference() {
  static const fs::path dir = [] {
    const auto d = kWork / "reference";
    const auto o = shell(kBondlab + " " + campaign(d));
    EXPECT_EQ(o.status, 0) << o.out;
    return d;
  }();
  return dir;
}

// A step halfway through the shearing of run `name`, between two periodic checkpoints.
long long step_inside(const std::string& name) {
  std::istringstream rows(read_file(reference() / "runs" / name / "series.csv"));
  std::string line;
  std::getline(rows, line);
  std::vector<long long> steps;
  while (std::getline(rows, line)) steps.push_back(std::stoll(line.substr(0, line.find(','))));
  EXPECT_GT(steps.size(), 4u);
  long long step = (steps.front() + steps.back()) / 2;
  return step % 1000 == 0 ? step + 1 : step;
}

class CampaignStop : public bondlab::testing::WorkDirectorySuite<kWork> {};

TEST_F(CampaignStop, SigtermStopsTheRunningRunCollectsNothingAndThePrintedCommandCompletesIt) {
  const auto reference_table = without_wall_time(reference() / "campaign.csv");
  const auto dir = kWork / "stopped";
  const long long stop = step_inside("sigma3-50kPa_rtb-1kN");
  const auto o = shell(kBondlab + " " + campaign(dir) + " --kill-run 1 --kill-at-step " +
                       std::to_string(stop) + " --kill-signal " + std::to_string(SIGTERM));
  ASSERT_EQ(o.status, 3) << o.out;
  EXPECT_NE(o.out.find("campaign: interrupted: sigma3-50kPa_rtb-1kN at step " + std::to_string(stop)),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("interrupted by SIGTERM with 1 run stopped, checkpoints written (4 to run, 0 finished "
                       "before)"),
            std::string::npos)
      << o.out;
  EXPECT_TRUE(fs::exists(dir / "runs" / "sigma3-50kPa_rtb-0kN" / "campaign_run.json"));
  const auto stopped = dir / "runs" / "sigma3-50kPa_rtb-1kN";
  EXPECT_TRUE(fs::exists(stopped / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(stopped / "campaign_run.json"));
  EXPECT_FALSE(fs::exists(stopped / ".bondlab-lock"));
  EXPECT_FALSE(fs::exists(dir / "runs" / "sigma3-100kPa_rtb-0kN")) << "no run starts after the signal";
  EXPECT_FALSE(fs::exists(dir / "campaign.csv"));
  EXPECT_FALSE(fs::exists(dir / ".bondlab-lock"));
  const auto resume = printed_command(o.out);
  ASSERT_NE(resume.find("--resume"), std::string::npos) << o.out;
  const auto again = shell("OMP_NUM_THREADS=1 " + resume);
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("1 finished before, 3 to run"), std::string::npos) << again.out;
  EXPECT_EQ(without_wall_time(dir / "campaign.csv"), reference_table);
}

#ifdef BONDLAB_MPIEXEC
const std::string kMpirun = std::string("OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1 ") +
                            BONDLAB_MPIEXEC + " --allow-run-as-root --oversubscribe -n 2 ";

// Rank 1 kills itself (SIGKILL) halfway through its first run; `mca` is how mpirun takes that.
void lose_rank_one_then_complete(const fs::path& dir, const std::string& mca, const std::string& timeout,
                                 long long step, const std::string& expected) {
  Background job(kMpirun + mca + BONDLAB_EXECUTABLE + " " + campaign(dir) + " --kill-rank 1 --kill-at-step " +
                     std::to_string(step) + " --rank-timeout " + timeout,
                 kWork / "mpi.txt");
  const int status = job.wait(std::chrono::seconds(120));
  ASSERT_NE(status, -1) << "the job hung:\n" << job.output();
  EXPECT_NE(status, 0) << job.output();
  EXPECT_NE(job.output().find(expected), std::string::npos) << job.output();
  EXPECT_NE(job.output().find("(rank 1)"), std::string::npos) << job.output();
  EXPECT_FALSE(fs::exists(dir / "campaign.csv"));
  // The rerun (any way: here one process) completes what the lost rank left.
  const auto again = shell(kBondlab + " " + campaign(dir));
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(without_wall_time(dir / "campaign.csv"), without_wall_time(reference() / "campaign.csv"));
}

TEST_F(CampaignStop, UnderMpirunARankKilledMidRunEndsTheJobAndRankZeroNamesItsRun) {
  // OpenMPI's default: mpirun ends the job when a rank dies, with SIGTERM to the others first.
  // Rank 0 learns it from that signal alone (its own timeout, 60 s, is far off).
  lose_rank_one_then_complete(kWork / "mpi_default", "", "60", step_inside("sigma3-50kPa_rtb-1kN"),
                              "campaign: no word after the signal from sigma3-");
}

TEST_F(CampaignStop, WhereMpirunGoesOnWithoutTheRankRankZeroDeclaresItLostAndEndsTheJob) {
  lose_rank_one_then_complete(kWork / "mpi_goes_on", "--mca orte_abort_on_non_zero_status 0 ", "2",
                              step_inside("sigma3-50kPa_rtb-1kN"),
                              "campaign: lost with its MPI rank: sigma3-");
}
#else
TEST_F(CampaignStop, UnderMpirunARankKilledMidRunEndsTheJobAndRankZeroNamesItsRun) {
  GTEST_SKIP() << "bondlab was built without MPI (install libopenmpi-dev openmpi-bin)";
}
#endif

}  // namespace
