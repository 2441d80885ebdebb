// Output sets: committed whole or not at all; stale temporaries of dead processes are removed.
#include "bondlab/common/output_set.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/input_error.hpp"

namespace {

namespace fs = std::filesystem;

fs::path fresh_directory(const std::string& name) {
  const auto dir =
      fs::temp_directory_path() / ("bondlab_outputset_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The id of a process that has ended and been reaped: no process runs under it.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

void touch(const fs::path& path, const std::string& text = "x") { std::ofstream(path) << text; }

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(OutputSet, FilesAppearOnlyAtCommitFollowedByTheMarker) {
  const auto dir = fresh_directory("commit");
  {
    bondlab::OutputSet set(dir);
    bondlab::write_file_atomically(set.staging() / "law.toml", [](std::ostream& out) { out << "law\n"; });
    bondlab::write_file_atomically(set.staging() / "report.json", [](std::ostream& out) { out << "{}\n"; });
    EXPECT_FALSE(fs::exists(dir / "law.toml"));
    EXPECT_FALSE(fs::exists(dir / bondlab::kCompletionMarker));
    const auto names = set.commit();
    EXPECT_EQ((std::vector<std::string>{"law.toml", "report.json"}), names);
  }
  EXPECT_EQ(read(dir / "law.toml"), "law\n");
  EXPECT_EQ(read(dir / bondlab::kCompletionMarker),
            "{\"complete\": true, \"files\": [\"law.toml\", \"report.json\"]}\n");
  // Nothing else is left: no staging directory, no temporary.
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 3u);
  fs::remove_all(dir);
}

TEST(OutputSet, AnAbandonedSetLeavesNoFileAndRemovesTheOldMarker) {
  const auto dir = fresh_directory("abandon");
  touch(dir / bondlab::kCompletionMarker, "{\"complete\": true}");
  {
    bondlab::OutputSet set(dir);
    // While a run writes, the directory is not complete.
    EXPECT_FALSE(fs::exists(dir / bondlab::kCompletionMarker));
    bondlab::write_file_atomically(set.staging() / "law.toml", [](std::ostream& out) { out << "law\n"; });
  }  // an exception or a failed fit: no commit
  EXPECT_FALSE(fs::exists(dir / "law.toml"));
  EXPECT_FALSE(fs::exists(dir / bondlab::kCompletionMarker));
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(OutputSet, StaleTemporariesOfDeadProcessesAreRemovedLiveOnesKept) {
  const auto dir = fresh_directory("stale");
  const std::string dead = std::to_string(dead_pid());
  const std::string live = std::to_string(::getppid());  // our parent runs while we do
  touch(dir / ("checkpoint.h5.tmp." + dead + ".3"));
  touch(dir / ("report.json.tmp." + dead + ".0"));
  // A plot being drawn when its run was killed (found by scripts/soak_campaign.sh: a SIGKILL during
  // a campaign run's plots left these in the run's directory after the resumed run had finished).
  for (const char* suffix : {".gp", ".png", ".log"}) touch(dir / ("q_axial_strain.png.tmp." + dead + suffix));
  touch(dir / ("q_axial_strain.png.tmp." + live + ".png"));
  fs::create_directories(dir / (".partial." + dead) / "inner");
  touch(dir / ("summary.json.tmp." + live + ".1"));
  touch(dir / "results.tmp.notapid.1");  // not one of ours: kept
  touch(dir / "series.csv");
  EXPECT_EQ(bondlab::remove_stale_temporaries(dir), 6u);
  EXPECT_FALSE(fs::exists(dir / ("checkpoint.h5.tmp." + dead + ".3")));
  EXPECT_FALSE(fs::exists(dir / ("q_axial_strain.png.tmp." + dead + ".gp")));
  EXPECT_FALSE(fs::exists(dir / ("q_axial_strain.png.tmp." + dead + ".png")));
  EXPECT_TRUE(fs::exists(dir / ("q_axial_strain.png.tmp." + live + ".png")));
  EXPECT_FALSE(fs::exists(dir / (".partial." + dead)));
  EXPECT_TRUE(fs::exists(dir / ("summary.json.tmp." + live + ".1")));
  EXPECT_TRUE(fs::exists(dir / "results.tmp.notapid.1"));
  EXPECT_TRUE(fs::exists(dir / "series.csv"));
  fs::remove_all(dir);
}

TEST(OutputSet, AtomicOutputFileCleansItsDirectoryOnFirstUse) {
  const auto dir = fresh_directory("atomic_clean");
  const std::string dead = std::to_string(dead_pid());
  touch(dir / ("sample.h5.tmp." + dead + ".0"));
  bondlab::write_file_atomically(dir / "sample.csv", [](std::ostream& out) { out << "a\n"; });
  EXPECT_FALSE(fs::exists(dir / ("sample.h5.tmp." + dead + ".0")));
  EXPECT_EQ(read(dir / "sample.csv"), "a\n");
  fs::remove_all(dir);
}

// A directory that only plots are drawn into (a campaign's figures/, found by
// scripts/soak_campaign.sh: a SIGKILL while the figures were drawn left their temporaries there).
TEST(OutputSet, APlotCleansItsDirectoryToo) {
  const auto dir = fresh_directory("plot_clean");
  const std::string dead = std::to_string(dead_pid());
  for (const char* suffix : {".gp", ".png", ".log"}) touch(dir / ("envelopes.png.tmp." + dead + suffix));
  (void)bondlab::render_png(dir / "q.png", "plot x", 200, 100);  // drawn or not (without gnuplot)
  for (const char* suffix : {".gp", ".png", ".log"})
    EXPECT_FALSE(fs::exists(dir / ("envelopes.png.tmp." + dead + suffix))) << suffix;
  fs::remove_all(dir);
}

TEST(OutputSet, AnUnwritableDirectoryIsAnInputErrorNamingTheOption) {
  // /proc refuses new files even to root (a chmod-ed directory would not stop root).
  try {
    bondlab::require_writable_directory("/proc", "--out");
    FAIL() << "/proc accepted a file";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(error.where().file, "--out");
    EXPECT_NE(std::string(error.what()).find("cannot write in directory /proc"), std::string::npos)
        << error.what();
  }
  EXPECT_THROW(bondlab::require_writable_directory("/nonexistent/dir", "--out"), bondlab::InputError);
  EXPECT_THROW(bondlab::create_output_directory("/proc/bondlab/out", "--out"), bondlab::InputError);
}

}  // namespace
