// One message per failure: a full disk while bondlab writes an HDF5 file (a sample, a checkpoint,
// results)
// prints its cause once, on one line of stderr, not libhdf5's line per failed close before it. A
// file-size limit (with SIGXFSZ ignored) makes writes fail as a full disk does, with EFBIG.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_logged.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::testing::read_file;

const fs::path kWork = fs::temp_directory_path() / ("bondlab_one_message." + std::to_string(::getpid()));

// Runs bondlab under a file-size limit of `blocks` × 1 KiB; stdout is dropped, stderr returned.
std::pair<int, std::string> run_on_a_full_disk(const std::string& arguments, int blocks) {
  const auto err = kWork / "stderr.txt";
  const auto o = bondlab::testing::run_logged("sh -c 'trap \"\" XFSZ; ulimit -f " + std::to_string(blocks) +
                                                  "; OMP_NUM_THREADS=1 exec " + BONDLAB_EXECUTABLE + " " +
                                                  arguments + " >/dev/null 2>" + err.string() + "'",
                                              kWork / "log.txt");
  return {o.status, read_file(err)};
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

class OneMessage : public bondlab::testing::WorkDirectorySuite<kWork> {};

const std::string kTiny = "--set sample.n_discs=60 --set sample.width=0.06 --set preparation.layers=1";

TEST_F(OneMessage, AFullDiskDuringPrepareSaysSoOnce) {
  const auto out = kWork / "full" / "sample.h5";
  fs::create_directories(out.parent_path());
  const auto [status, err] = run_on_a_full_disk("prepare " + kTiny + " --out " + out.string(), 8);
  EXPECT_EQ(status, 1) << err;
  const auto lines = lines_of(err);
  ASSERT_EQ(lines.size(), 1u) << err;
  EXPECT_EQ(lines[0], "bondlab prepare: failed: cannot write " + out.string() + ": File too large");
  EXPECT_TRUE(fs::is_empty(out.parent_path()));
}

TEST_F(OneMessage, AFullDiskDuringABiaxialRunSaysSoOnce) {
  const auto sample = kWork / "sample.h5";
  ASSERT_EQ(bondlab::testing::run_logged(
                std::string(BONDLAB_EXECUTABLE) + " prepare " + kTiny + " --out " + sample.string(),
                kWork / "log.txt")
                .status,
            0);
  const auto dir = kWork / "full_biaxial";
  const auto [status, err] = run_on_a_full_disk(
      "biaxial --sample " + sample.string() +
          " --rtb 1kN --no-plots --no-progress --set biaxial.max_axial_strain=0.002 --out " + dir.string(),
      16);
  EXPECT_EQ(status, 1) << err;
  const auto lines = lines_of(err);
  ASSERT_EQ(lines.size(), 1u) << err;
  // The first HDF5 file that does not fit (the checkpoint or the results, by the limit and the size).
  EXPECT_TRUE(lines[0].starts_with("bondlab biaxial: failed: cannot write " + dir.string() + "/"))
      << lines[0];
  EXPECT_TRUE(lines[0].ends_with(".h5: File too large")) << lines[0];
}

}  // namespace
