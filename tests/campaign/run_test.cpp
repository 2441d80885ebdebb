// The campaign library's whole-campaign call: a small campaign runs, is collected and marked
// complete; called again it skips what is finished; a run whose directory is gone is run again and
// the collected table is the same as before (but for its wall time). The observer of the runs'
// progress sees every run start, its records and its end, with the tally; a stop it requests stops
// the campaign as a signal does, and the next call resumes it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bondlab/campaign/campaign.hpp"
#include "bondlab/campaign/plan.hpp"
#include "bondlab/campaign/runner.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/interrupt.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/dem/sample_file.hpp"

namespace {

namespace fs = std::filesystem;
namespace cp = bondlab::campaign;

const fs::path kWork =
    fs::path(BONDLAB_BINARY_DIR) / "tests" / "campaign" / ("run." + std::to_string(::getpid()));

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// campaign.csv without the wall_time_s column (it depends on the machine, nothing else does).
std::string table_without_wall_time(const fs::path& csv) {
  std::istringstream in(read(csv));
  std::string line, out;
  std::getline(in, line);
  std::size_t wall = 0, k = 0;
  for (std::istringstream header(line); std::getline(header, out, ','); ++k)
    if (out == "wall_time_s") wall = k;
  std::string result = line + "\n";
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string cell;
    for (k = 0; std::getline(cells, cell, ','); ++k)
      if (k != wall) result += cell + ",";
    result += "\n";
  }
  return result;
}

cp::CampaignOptions small_campaign() {
  fs::create_directories(kWork);
  const auto file = kWork / "small.toml";
  std::ofstream(file) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                      << "/data/dem/paper.toml\"\n"
                         "set = [\"sample.n_discs=200\", \"sample.width=0.08\", \"preparation.layers=2\"]\n"
                         "seeds = [3]\n"
                         "[run]\nrtb = \"1kN\"\nset = [\"biaxial.max_axial_strain=0.01\"]\n"
                         "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"100kPa\"]\n";
  cp::CampaignOptions o;
  o.config = file;
  o.out = kWork / "out";
  o.plots = false;
  o.progress = false;
  o.threads_per_run = 1;
  return o;
}

TEST(CampaignRun, RunsCollectsSkipsWhatIsFinishedAndRerunsWhatIsMissing) {
  fs::remove_all(kWork);
  const auto o = small_campaign();
  std::ostringstream report;
  const auto first = cp::run_campaign(o, report);
  ASSERT_EQ(first.status, cp::CampaignStatus::complete) << report.str();
  EXPECT_EQ(first.runs, 2u);
  EXPECT_EQ(first.ran, 2u);
  EXPECT_EQ(first.finished_before, 0u);
  EXPECT_EQ(first.failed, 0u);
  EXPECT_TRUE(fs::exists(o.out / bondlab::kCompletionMarker));
  const auto table = table_without_wall_time(o.out / "campaign.csv");
  EXPECT_NE(table.find("sigma3"), std::string::npos) << table;

  std::ostringstream again;
  const auto second = cp::run_campaign(o, again);
  EXPECT_EQ(second.status, cp::CampaignStatus::complete) << again.str();
  EXPECT_EQ(second.finished_before, 2u);
  EXPECT_EQ(second.ran, 0u);
  EXPECT_EQ(table_without_wall_time(o.out / "campaign.csv"), table);

  const auto plan = cp::load_plan(o.config, {}, {});
  fs::remove_all(cp::run_directory(o.out, plan.runs[1]));
  std::ostringstream third_report;
  const auto third = cp::run_campaign(o, third_report);
  EXPECT_EQ(third.status, cp::CampaignStatus::complete) << third_report.str();
  EXPECT_EQ(third.finished_before, 1u);
  EXPECT_EQ(third.ran, 1u);
  EXPECT_EQ(table_without_wall_time(o.out / "campaign.csv"), table);
  fs::remove_all(kWork);
}

TEST(CampaignRun, TheObserverSeesEveryRunAndAStopItRequestsIsResumed) {
  fs::remove_all(kWork);
  auto o = small_campaign();
  std::vector<cp::ProgressEvent> events;
  bool stop = true;
  o.observer = [&](const cp::ProgressEvent& e) {
    events.push_back(e);
    // As the Python module does when its callable raises: a stop, halfway through the second run.
    if (stop && e.event == "step" && e.index == 1 && e.axial_strain > 0.005)
      bondlab::request_interrupt(SIGINT);
  };
  std::ostringstream report;
  EXPECT_THROW((void)cp::run_campaign(o, report), bondlab::Interrupted);
  bondlab::clear_interrupt();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().event, "started");
  EXPECT_EQ(events.front().index, 0u);
  EXPECT_EQ(events.front().to_run, 2u);
  std::size_t finished = 0, stopped = 0;
  double strain = -1.0;
  for (const auto& e : events) {
    if (e.event == "step" && e.index == 0 && !e.consolidating) {
      EXPECT_GE(e.axial_strain, strain);  // the records of a run in order
      EXPECT_DOUBLE_EQ(e.target_strain, 0.01);
      EXPECT_GT(e.steps, 0);
      strain = e.axial_strain;
    }
    if (e.event == "finished") {
      ++finished;
      EXPECT_EQ(e.run, events.front().run);
      EXPECT_EQ(e.done, 1u);
      EXPECT_EQ(e.failed, 0u);
      EXPECT_GT(e.seconds, 0.0);
    }
    if (e.event == "interrupted") {
      ++stopped;
      EXPECT_EQ(e.index, 1u);
      EXPECT_EQ(e.stopped, 1u);
      EXPECT_NE(e.reason.find("checkpoint"), std::string::npos) << e.reason;
    }
  }
  EXPECT_GT(strain, 0.009);  // the first run's records reach its target strain
  EXPECT_EQ(finished, 1u);
  EXPECT_EQ(stopped, 1u);
  const auto plan = cp::load_plan(o.config, {}, {});
  EXPECT_TRUE(fs::exists(cp::run_directory(o.out, plan.runs[1]) / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(o.out / bondlab::kCompletionMarker));

  events.clear();
  stop = false;
  const auto resumed = cp::run_campaign(o, report);
  EXPECT_EQ(resumed.status, cp::CampaignStatus::complete) << report.str();
  EXPECT_EQ(resumed.finished_before, 1u);
  EXPECT_EQ(resumed.ran, 1u);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().event, "finished");
  EXPECT_EQ(events.back().finished_before, 1u);
  EXPECT_NE(read(cp::run_directory(o.out, plan.runs[1]) / cp::kMarkerName).find("\"resumed\": true"),
            std::string::npos);
  fs::remove_all(kWork);
}

// Replicate samples prepared two at a time, each on one thread, are the samples prepared one after
// another: bit for bit.
TEST(CampaignRun, SamplesPreparedAtOnceAreTheSamplesPreparedInTurn) {
  fs::create_directories(kWork);
  const auto file = kWork / "replicates.toml";
  std::ofstream(file) << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
                      << "/data/dem/paper.toml\"\n"
                         "set = [\"sample.n_discs=150\", \"sample.width=0.07\", \"preparation.layers=2\"]\n"
                         "seeds = [4, 5, 6]\n"
                         "[run]\nrtb = \"1kN\"\n[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\"]\n";
  const auto plan = cp::load_plan(file, {}, {});
  const std::vector<std::size_t> all{0, 1, 2};
  cp::prepare_samples(plan, kWork / "in_turn", {}, all, 1, 0);
  cp::prepare_samples(plan, kWork / "at_once", {}, all, 2, 1);
  for (const std::size_t k : all) {
    // The files differ in the preparation's wall time only: compare what they hold.
    const auto a = bondlab::dem::read_sample(cp::sample_path(plan, kWork / "in_turn", k));
    const auto b = bondlab::dem::read_sample(cp::sample_path(plan, kWork / "at_once", k));
    EXPECT_EQ(a.state.particles.x, b.state.particles.x) << "seed " << plan.seeds[k];
    EXPECT_EQ(a.state.particles.y, b.state.particles.y) << "seed " << plan.seeds[k];
    EXPECT_EQ(a.state.particles.inv_inertia, b.state.particles.inv_inertia) << "seed " << plan.seeds[k];
    EXPECT_EQ(a.state.contacts.size(), b.state.contacts.size()) << "seed " << plan.seeds[k];
    EXPECT_EQ(a.report.void_ratio, b.report.void_ratio) << "seed " << plan.seeds[k];
  }
  EXPECT_NE(bondlab::dem::read_sample(cp::sample_path(plan, kWork / "at_once", 0)).state.particles.x,
            bondlab::dem::read_sample(cp::sample_path(plan, kWork / "at_once", 1)).state.particles.x);
  // A sample there already is kept (and checked), not prepared again.
  const auto before = fs::last_write_time(cp::sample_path(plan, kWork / "at_once", 0));
  cp::prepare_samples(plan, kWork / "at_once", {}, all, 2, 1);
  EXPECT_EQ(fs::last_write_time(cp::sample_path(plan, kWork / "at_once", 0)), before);
}

TEST(CampaignRun, BadOptionsAreInputErrors) {
  auto o = small_campaign();
  o.only = 5;
  std::ostringstream report;
  EXPECT_THROW((void)cp::run_campaign(o, report), bondlab::InputError);
  o.only.reset();
  o.jobs = 0;
  EXPECT_THROW((void)cp::run_campaign(o, report), bondlab::InputError);
  fs::remove_all(kWork);
}

}  // namespace
