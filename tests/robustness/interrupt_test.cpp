// SIGTERM, SIGINT and SIGHUP end a long run cleanly (common/interrupt.hpp): the run writes a
// checkpoint at the next step, removes its staging files, says where it stopped and which command
// resumes it, and exits with code 3; the command it prints resumes it to the very series an
// uninterrupted run gives. Each case is a real bondlab process on a 200-disc sample.
#include <gtest/gtest.h>

#include <chrono>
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
using bondlab::testing::wait_until;

const fs::path kWork = fs::temp_directory_path() / ("bondlab_interrupt." + std::to_string(::getpid()));
const std::string kBondlab = std::string("OMP_NUM_THREADS=1 ") + BONDLAB_EXECUTABLE;

Outcome run(const std::string& arguments) {
  return bondlab::testing::run_logged(kBondlab + " " + arguments, kWork / "log.txt");
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ignored;
  for (fs::directory_iterator it(dir, ignored), end; !ignored && it != end; it.increment(ignored))
    names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The command an interrupted bondlab printed after "resume with: " (or "start it again with: ").
std::string printed_command(const std::string& output, const std::string& lead = "resume with: ") {
  const auto at = output.find(lead);
  if (at == std::string::npos) return {};
  const auto start = at + lead.size();
  return output.substr(start, output.find('\n', start) - start);
}

// The steps of a series.csv (its first column).
std::vector<long long> steps_of(const fs::path& series) {
  std::istringstream rows(read_file(series));
  std::string line;
  std::getline(rows, line);
  std::vector<long long> steps;
  while (std::getline(rows, line)) steps.push_back(std::stoll(line.substr(0, line.find(','))));
  return steps;
}

class Interrupt : public bondlab::testing::WorkDirectorySuite<kWork> {
 protected:
  // 200 discs, prepared once per test process.
  static const fs::path& sample() {
    static const fs::path path = [] {
      const auto p = kWork / "sample.h5";
      const auto o =
          run("prepare --set sample.n_discs=200 --set sample.width=0.08 --set preparation.layers=2 "
              "--out " +
              p.string());
      EXPECT_EQ(o.status, 0) << o.out;
      return p;
    }();
    return path;
  }
  static std::string test(double strain) {
    return "biaxial --sample " + sample().string() +
           " --sigma3 100kPa --rtb 1kN --no-plots --no-progress --set biaxial.checkpoint_every=1000"
           " --set biaxial.max_axial_strain=" +
           std::to_string(strain);
  }
  // The finished run's series, for comparison.
  static std::string whole(double strain, const std::string& name) {
    const auto dir = kWork / name;
    const auto o = run(test(strain) + " --out " + dir.string());
    EXPECT_EQ(o.status, 0) << o.out;
    return read_file(dir / "series.csv");
  }
  // What an interrupted biaxial leaves: its checkpoint, nothing staged, no lock, no results.
  static void expect_only_checkpoint(const fs::path& dir) {
    for (const auto& name : entries(dir)) EXPECT_EQ(name, "checkpoint.h5") << "left in " << dir;
    EXPECT_TRUE(fs::exists(dir / "checkpoint.h5"));
  }
};

TEST_F(Interrupt, SigtermWhileShearingCheckpointsSaysWhereAndResumesBitIdentically) {
  const std::string reference = whole(0.01, "whole");
  const auto steps = steps_of(kWork / "whole" / "series.csv");
  ASSERT_GT(steps.size(), 4u);
  long long stop = (steps.front() + steps.back()) / 2;
  if (stop % 1000 == 0) ++stop;  // between two periodic checkpoints: only the one the signal writes
  const auto dir = kWork / "stopped";
  const auto o = run(test(0.01) + " --out " + dir.string() + " --kill-at-step " + std::to_string(stop) +
                     " --kill-signal " + std::to_string(SIGTERM));
  EXPECT_EQ(o.status, 3) << o.out;
  EXPECT_NE(o.out.find("interrupted by SIGTERM at step " + std::to_string(stop) + " (t = "),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("shearing); checkpoint " + (dir / "checkpoint.h5").string() + " written"),
            std::string::npos)
      << o.out;
  expect_only_checkpoint(dir);
  // The command it printed, as printed, resumes it.
  const std::string resume = printed_command(o.out);
  ASSERT_NE(resume.find(" --resume"), std::string::npos) << o.out;
  const auto again = bondlab::testing::run_logged("OMP_NUM_THREADS=1 " + resume, kWork / "resume.txt");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(read_file(dir / "series.csv"), reference);
  EXPECT_FALSE(fs::exists(dir / "checkpoint.h5"));
}

TEST_F(Interrupt, SigintWhileConsolidatingResumesBitIdentically) {
  const std::string reference = whole(0.005, "whole");
  const auto shear_start = steps_of(kWork / "whole" / "series.csv").front();
  const auto dir = kWork / "stopped";
  // The sample ends its preparation at some step; consolidation takes the steps up to shear_start.
  const long long stop = shear_start - 301;
  const auto o = run(test(0.005) + " --out " + dir.string() + " --kill-at-step " + std::to_string(stop) +
                     " --kill-signal " + std::to_string(SIGINT));
  ASSERT_EQ(o.status, 3) << o.out;
  EXPECT_NE(o.out.find("interrupted by SIGINT at step " + std::to_string(stop)), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("consolidating"), std::string::npos) << o.out;
  expect_only_checkpoint(dir);
  ASSERT_EQ(run(test(0.005) + " --out " + dir.string() + " --resume").status, 0);
  EXPECT_EQ(read_file(dir / "series.csv"), reference);
}

TEST_F(Interrupt, ExternalSigtermStopsWithinSecondsAndTheRunResumes) {
  const std::string reference = whole(0.05, "whole");
  const auto dir = kWork / "stopped";
  Background job(kBondlab + " " + test(0.05) + " --out " + dir.string(), kWork / "job.txt");
  ASSERT_TRUE(wait_until([&] { return fs::exists(dir / "checkpoint.h5"); })) << job.output();
  const auto sent = std::chrono::steady_clock::now();
  job.signal(SIGTERM);
  const int status = job.wait();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_EQ(status, 3) << job.output();
  EXPECT_LT(seconds, 5.0) << "the issue's bound at full size; this sample stops in milliseconds";
  EXPECT_NE(job.output().find("interrupted by SIGTERM at step "), std::string::npos) << job.output();
  expect_only_checkpoint(dir);
  ASSERT_EQ(run(test(0.05) + " --out " + dir.string() + " --resume").status, 0);
  EXPECT_EQ(read_file(dir / "series.csv"), reference);
}

TEST_F(Interrupt, ASecondSignalEndsAtOnceAndTheCheckpointBeforeStaysValid) {
  const std::string reference = whole(0.05, "whole");
  const auto dir = kWork / "stopped";
  Background job(kBondlab + " " + test(0.05) + " --out " + dir.string(), kWork / "job.txt");
  ASSERT_TRUE(wait_until([&] { return fs::exists(dir / "checkpoint.h5"); })) << job.output();
  // Two signals back to back: the second comes while the first one's checkpoint is being written.
  job.signal(SIGHUP);
  job.signal(SIGINT);
  ASSERT_EQ(job.wait(), 3) << job.output();
  EXPECT_NE(job.output().find(" received: stopping at the next step boundary"), std::string::npos)
      << job.output();
  EXPECT_NE(job.output().find("second signal: ending now"), std::string::npos) << job.output();
  // Whatever checkpoint is there is whole (sealed), and the next run resumes from it.
  const auto again = run(test(0.05) + " --out " + dir.string() + " --resume");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(read_file(dir / "series.csv"), reference);
}

TEST_F(Interrupt, TheConvergenceCheckStopsInItsHalvedRunAndResumes) {
  const std::string check = " --check-convergence damping";
  const auto reference = kWork / "whole";
  ASSERT_EQ(run(test(0.01) + check + " --out " + reference.string()).status, 0);
  const auto dir = kWork / "stopped";
  Background job(kBondlab + " " + test(0.01) + check + " --out " + dir.string(), kWork / "job.txt");
  ASSERT_TRUE(wait_until([&] { return fs::exists(dir / "checkpoint_half_damping.h5"); })) << job.output();
  job.signal(SIGTERM);
  ASSERT_EQ(job.wait(), 3) << job.output();
  EXPECT_NE(job.output().find("checkpoint_half_damping.h5 written"), std::string::npos) << job.output();
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  for (const auto& name : entries(dir)) EXPECT_FALSE(name.starts_with(".partial.")) << name;
  ASSERT_EQ(run(test(0.01) + check + " --out " + dir.string() + " --resume").status, 0);
  for (const char* file : {"series.csv", "series_half_damping.csv"})
    EXPECT_EQ(read_file(dir / file), read_file(reference / file)) << file;
}

TEST_F(Interrupt, AnInterruptedPreparationWritesNothingAndSaysItStartsOver) {
  const auto out = kWork / "prepared" / "sample.h5";
  fs::create_directories(out.parent_path());
  Background job(kBondlab + " prepare --set sample.n_discs=800 --set sample.width=0.16 --out " + out.string(),
                 kWork / "job.txt");
  ASSERT_TRUE(wait_until([&] { return job.output().find("grading:") != std::string::npos; })) << job.output();
  job.signal(SIGTERM);
  ASSERT_EQ(job.wait(), 3) << job.output();
  EXPECT_NE(job.output().find("of the preparation"), std::string::npos) << job.output();
  EXPECT_NE(job.output().find("nothing was written"), std::string::npos) << job.output();
  EXPECT_NE(job.output().find("start it again with: "), std::string::npos) << job.output();
  EXPECT_TRUE(entries(out.parent_path()).empty());
}

TEST_F(Interrupt, TheBootstrapStopsBetweenReplicatesAndWritesNothing) {
  const auto out = kWork / "calibrated";
  Background job(kBondlab + " calibrate " + std::string(BONDLAB_SOURCE_DIR) +
                     "/data/rod/base_law_paper_values.csv --bootstrap 100000 --no-plots --out " +
                     out.string(),
                 kWork / "job.txt");
  // The lock is taken before the fit: the command is under way.
  ASSERT_TRUE(wait_until([&] { return fs::exists(out / ".bondlab-lock"); })) << job.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the fit (0.1 s) is done by then
  job.signal(SIGTERM);
  ASSERT_EQ(job.wait(), 3) << job.output();
  EXPECT_NE(job.output().find("of 100000 bootstrap replicates"), std::string::npos) << job.output();
  EXPECT_NE(job.output().find("start it again with: "), std::string::npos) << job.output();
  EXPECT_FALSE(fs::exists(out)) << "the directory the command created goes with its lock";
}

}  // namespace
