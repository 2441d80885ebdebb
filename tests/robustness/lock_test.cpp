// One writer per output directory (common/output_lock.hpp): the lock itself (exclusive, shared,
// a stale one taken over), and end to end: a second biaxial into a DIR in use is refused with exit
// code 2 naming the holder, a killed run's lock is taken over by the next, and `campaign --only`
// tasks of distinct runs go on side by side while the same run twice, or the whole campaign beside
// them, is refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "../support/run_logged.hpp"
#include "bondlab/common/command_line.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::kLockName;
using bondlab::OutputLock;
using bondlab::testing::Background;
using bondlab::testing::Outcome;
using bondlab::testing::wait_until;

const fs::path kWork = fs::temp_directory_path() / ("bondlab_lock." + std::to_string(::getpid()));
const std::string kBondlab = std::string("OMP_NUM_THREADS=1 ") + BONDLAB_EXECUTABLE;

Outcome run(const std::string& arguments) {
  return bondlab::testing::run_logged(kBondlab + " " + arguments, kWork / "log.txt");
}

std::string host() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

class Lock : public bondlab::testing::WorkDirectorySuite<kWork> {};

TEST_F(Lock, ASecondWriterIsRefusedNamingTheHolderAndTheLockGoesWithItsHolder) {
  const char* argv[] = {"bondlab", "biaxial", "--out", "a dir"};
  bondlab::record_command_line(4, argv);
  const auto dir = kWork / "new" / "out";
  {
    const OutputLock first(dir);
    EXPECT_TRUE(fs::exists(dir / kLockName));
    try {
      const OutputLock second(dir);
      ADD_FAILURE() << "a second lock was granted";
    } catch (const bondlab::InputError& refused) {
      const std::string message = refused.what();
      EXPECT_NE(message.find("--out"), std::string::npos) << message;
      EXPECT_NE(message.find("pid " + std::to_string(::getpid()) + " on host " + host()), std::string::npos)
          << message;
      EXPECT_NE(message.find("since 20"), std::string::npos) << message;  // the start time, UTC
      EXPECT_NE(message.find("bondlab biaxial --out 'a dir'"), std::string::npos) << message;
    }
  }
  // Released: the file is gone, and so are the directories the lock had to create (still empty).
  EXPECT_FALSE(fs::exists(kWork / "new"));
  const OutputLock again(dir);  // and it can be taken again
  EXPECT_TRUE(fs::exists(dir / kLockName));
}

TEST_F(Lock, AStaleLockIsTakenOverAndSaidSo) {
  const auto dir = kWork / "stale";
  fs::create_directories(dir);
  // A holder that ended without releasing: its file names it, but nobody holds the flock.
  std::ofstream(dir / kLockName) << "pid=999999999\nhost=" << host()
                                 << "\nstarted=2026-01-01T00:00:00Z\ncommand=bondlab biaxial\n";
  ::testing::internal::CaptureStderr();
  {
    const OutputLock taken(dir);
    const auto holder = bondlab::read_lock_holder(dir);
    ASSERT_TRUE(holder.has_value());
    EXPECT_EQ(holder->pid, static_cast<long>(::getpid()));
    EXPECT_EQ(holder->host, host());
  }
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(said.find("taking over the lock"), std::string::npos) << said;
  EXPECT_NE(said.find("pid 999999999"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(dir / kLockName));
  EXPECT_TRUE(fs::exists(dir)) << "a directory the lock did not create stays";
}

TEST_F(Lock, SharedHoldersGoTogetherAndKeepAnExclusiveOneOut) {
  const auto dir = kWork / "shared";
  {
    const OutputLock task_a(dir, "--out", OutputLock::Mode::shared);
    const OutputLock task_b(dir, "--out", OutputLock::Mode::shared);
    try {
      const OutputLock whole(dir);
      ADD_FAILURE() << "an exclusive lock beside shared ones";
    } catch (const bondlab::InputError& refused) {
      EXPECT_NE(std::string(refused.what()).find("campaign --only"), std::string::npos) << refused.what();
    }
  }
  EXPECT_FALSE(fs::exists(dir / kLockName));  // the last shared holder removed it
}

// ---- end to end -------------------------------------------------------------------------------

const std::string kSample =
    "prepare --set sample.n_discs=200 --set sample.width=0.08 --set preparation.layers=2 --out ";

TEST_F(Lock, TwoBiaxialRunsIntoOneDirectoryTheSecondIsRefusedWithExitTwo) {
  const auto sample = kWork / "sample.h5";
  ASSERT_EQ(run(kSample + sample.string()).status, 0);
  const std::string test = "biaxial --sample " + sample.string() +
                           " --rtb 1kN --no-plots --no-progress --set biaxial.max_axial_strain=0.1 --out ";
  const auto dir = kWork / "one";
  Background first(kBondlab + " " + test + dir.string(), kWork / "first.txt");
  ASSERT_TRUE(wait_until([&] { return bondlab::read_lock_holder(dir).has_value(); })) << first.output();
  const auto second = run(test + dir.string());
  EXPECT_EQ(second.status, 2) << second.out;
  EXPECT_NE(second.out.find("is being written by another bondlab (pid " + std::to_string(first.pid()) +
                            " on host " + host() + ", since "),
            std::string::npos)
      << second.out;
  first.signal(SIGTERM);  // the first goes on undisturbed by the refusal; end it early
  EXPECT_EQ(first.wait(), 3) << first.output();
}

TEST_F(Lock, TheLockOfAKilledRunIsTakenOverByTheNextRun) {
  const auto sample = kWork / "sample.h5";
  ASSERT_EQ(run(kSample + sample.string()).status, 0);
  const std::string test = "biaxial --sample " + sample.string() +
                           " --rtb 1kN --no-plots --no-progress --set biaxial.max_axial_strain=0.005 "
                           "--set biaxial.checkpoint_every=1000 --out ";
  const auto dir = kWork / "killed";
  const auto killed = run(test + dir.string() + " --kill-at-step 160001");
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.out;
  const auto holder = bondlab::read_lock_holder(dir);
  ASSERT_TRUE(holder.has_value());
  const auto next = run(test + dir.string() + " --resume");
  ASSERT_EQ(next.status, 0) << next.out;
  EXPECT_NE(next.out.find("taking over the lock " + (dir / kLockName).string() + " left by pid " +
                          std::to_string(holder->pid)),
            std::string::npos)
      << next.out;
  EXPECT_FALSE(fs::exists(dir / kLockName));
}

TEST_F(Lock, JobArrayTasksLockTheirRunsSoDistinctRunsGoOnAndTheSameRunTwiceIsRefused) {
  const auto config = kWork / "campaign.toml";
  std::ofstream(config)
      << "format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"" << BONDLAB_SOURCE_DIR
      << "/data/dem/paper.toml\"\nset = [\"sample.n_discs=200\", \"sample.width=0.08\", "
         "\"preparation.layers=2\"]\nseeds = [3]\n[run]\nset = "
         "[\"biaxial.max_axial_strain=0.1\"]\nrtb = \"1kN\"\n[[axis]]\nkey = \"sigma3\"\nvalues = "
         "[\"50kPa\", \"100kPa\"]\n";
  const auto dir = kWork / "campaign";
  const std::string campaign =
      "campaign --config " + config.string() + " --out " + dir.string() + " --no-plots --no-progress";
  Background task0(kBondlab + " " + campaign + " --only 0", kWork / "task0.txt");
  ASSERT_TRUE(wait_until([&] {
    return bondlab::read_lock_holder(dir / "runs" / "sigma3-50kPa").has_value();
  })) << task0.output();
  const auto twice = run(campaign + " --only 0");
  EXPECT_EQ(twice.status, 2) << twice.out;
  EXPECT_NE(twice.out.find("--only 0: " + (dir / "runs" / "sigma3-50kPa").string() +
                           " is being written by another bondlab (pid " + std::to_string(task0.pid())),
            std::string::npos)
      << twice.out;
  const auto whole = run(campaign);
  EXPECT_EQ(whole.status, 2) << whole.out;
  EXPECT_NE(whole.out.find("job-array tasks of this campaign"), std::string::npos) << whole.out;
  const auto task1 = run(campaign + " --only 1");  // another run: goes on beside task 0
  EXPECT_EQ(task1.status, 0) << task1.out;
  EXPECT_EQ(task0.wait(), 0) << task0.output();
  const auto collect = run(campaign);
  EXPECT_EQ(collect.status, 0) << collect.out;
  EXPECT_NE(collect.out.find("2 finished before, 0 to run"), std::string::npos) << collect.out;
  EXPECT_FALSE(fs::exists(dir / kLockName));
}

}  // namespace
