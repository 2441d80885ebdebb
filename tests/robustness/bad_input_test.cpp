// The bad-input corpus of issue 13, end to end: each case asserts the exit code (2 bad input,
// 1 failed run, never a signal), a message that names the problem, and that nothing was written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "../support/run_logged.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/dem/sample_file.hpp"

namespace {

namespace fs = std::filesystem;

// One directory per test process (CTest runs the cases as separate processes, in parallel).
const fs::path kWork = fs::temp_directory_path() / ("bondlab_robustness." + std::to_string(::getpid()));
const fs::path kSource = BONDLAB_SOURCE_DIR;

using bondlab::testing::Outcome;

// Runs bondlab; `prefix` is shell code run before it in the same process (ulimit, trap).
Outcome run(const std::string& arguments, const std::string& prefix = "") {
  return bondlab::testing::run_logged(
      "sh -c '" + prefix + " OMP_NUM_THREADS=1 exec " + BONDLAB_EXECUTABLE + " " + arguments + "'",
      kWork / "log.txt");
}

std::string read(const fs::path& p) { return bondlab::testing::read_file(p); }

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Entries of a directory (empty when it does not exist).
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ignored;
  for (fs::directory_iterator it(dir, ignored), end; !ignored && it != end; it.increment(ignored))
    names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += n + " ";
  return s;
}

const std::string kTiny = "--set sample.n_discs=60 --set sample.width=0.06 --set preparation.layers=1";
const std::string kShort = " --set biaxial.max_axial_strain=0.002 --no-plots --no-progress";

class Robustness : public bondlab::testing::WorkDirectorySuite<kWork> {
 protected:
  // A tiny prepared sample, made once per process.
  static const fs::path& sample() {
    static const fs::path path = [] {
      const auto p = kWork / "sample.h5";
      const auto o = run("prepare " + kTiny + " --out " + p.string());
      EXPECT_EQ(o.status, 0) << o.out;
      return p;
    }();
    return path;
  }
  // The tiny sample with one disc changed, written through the library as `name`.
  static fs::path altered_sample(const std::string& name,
                                 const std::function<void(bondlab::dem::Sample&)>& change) {
    auto s = bondlab::dem::read_sample(sample());
    change(s);
    const auto p = kWork / name;
    bondlab::dem::write_sample(p, s);
    return p;
  }
  static void expect_bad_input(const Outcome& o, const std::string& message) {
    EXPECT_EQ(o.status, 2) << o.out;
    EXPECT_NE(o.out.find(message), std::string::npos) << "expected '" << message << "' in:\n" << o.out;
    EXPECT_EQ(o.out.find("terminate"), std::string::npos) << o.out;
  }
};

// ---- exit contract: HDF5 exceptions, unwritable outputs, full disks -----------------------------

TEST_F(Robustness, SampleThatIsADirectoryIsBadInput) {
  const auto out = kWork / "dir_sample_out";
  expect_bad_input(run("biaxial --sample " + kWork.string() + " --rtb 1kN --out " + out.string()),
                   "is a directory, not a sample file");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Robustness, SampleThatIsNotHdf5OrTruncatedIsBadInput) {
  const auto text = kWork / "text.h5";
  write(text, "not an hdf5 file\n");
  const auto out = kWork / "nothdf5_out";
  expect_bad_input(run("biaxial --sample " + text.string() + " --rtb 1kN --out " + out.string()),
                   "not a bondlab sample");
  const auto bytes = read(sample());
  const auto cut = kWork / "truncated.h5";
  write(cut, bytes.substr(0, bytes.size() / 2));
  expect_bad_input(run("biaxial --sample " + cut.string() + " --rtb 1kN --out " + out.string()),
                   cut.string() + ": the sample file is damaged");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Robustness, SampleChangedAfterItWasWrittenIsRefusedByItsSeal) {
  const auto out = kWork / "changed_out";
  const auto bytes = read(sample());
  // One byte in the middle (HDF5 data), and the tail zero-filled as a full disk leaves it: libhdf5
  // would read both without complaint and hand over wrong values.
  auto flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  const auto one_byte = kWork / "one_byte.h5";
  write(one_byte, flipped);
  expect_bad_input(run("biaxial --sample " + one_byte.string() + " --rtb 1kN --out " + out.string()),
                   "length or checksum does not match");
  auto zeroed = bytes;
  std::fill(zeroed.begin() + static_cast<std::ptrdiff_t>(zeroed.size() - 4096), zeroed.end(), '\0');
  const auto zero_tail = kWork / "zero_tail.h5";
  write(zero_tail, zeroed);
  expect_bad_input(run("biaxial --sample " + zero_tail.string() + " --rtb 1kN --out " + out.string()),
                   "filled with zeros by a full disk");
  // A plain HDF5 file (the sample without its user block) is not read by libhdf5 on bondlab's behalf.
  const auto unsealed = kWork / "unsealed.h5";
  write(unsealed, bytes.substr(512));
  expect_bad_input(run("biaxial --sample " + unsealed.string() + " --rtb 1kN --out " + out.string()),
                   "an HDF5 file without bondlab's integrity seal");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Robustness, PrepareIntoAnUnwritableDirectoryFailsBeforeThePreparation) {
  const auto o = run("prepare " + kTiny + " --out /proc/sample.h5");
  expect_bad_input(o, "--out: cannot write in directory /proc");
  EXPECT_EQ(o.out.find("layer 1/"), std::string::npos) << "the preparation ran first:\n" << o.out;
}

TEST_F(Robustness, BiaxialIntoAnUnwritableDirectoryIsBadInput) {
  const auto o = run("biaxial --sample " + sample().string() + " --rtb 1kN --out /proc/bondlab_out" + kShort);
  expect_bad_input(o, "--out: cannot create directory /proc/bondlab_out");
}

TEST_F(Robustness, RodtestAndDiagnoseCommitTheirOutputsAsOneSet) {
  const auto rod = kWork / "rodtest_set";
  const auto r = run("rodtest --rtb 1kN --suite paper --no-plots --out " + rod.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(joined(entries(rod)), ".bondlab-complete envelope.csv law.toml rod_tests.csv summary.json ");
  EXPECT_NE(read(rod / bondlab::kCompletionMarker).find("\"law.toml\""), std::string::npos);
  const auto diagnosis = kWork / "diagnose_set";
  const auto d = run("diagnose " + (kSource / "data/rod/base_law_paper_values.csv").string() +
                     " --effects shear_softening --max-effects 1 --no-plots --out " + diagnosis.string());
  ASSERT_EQ(d.status, 0) << d.out;
  EXPECT_EQ(entries(diagnosis).front(), ".bondlab-complete");
  EXPECT_NE(read(diagnosis / bondlab::kCompletionMarker).find("\"diagnosis.json\""), std::string::npos);
  // Refused before the search, not after it.
  expect_bad_input(run("diagnose " + (kSource / "data/rod/base_law_paper_values.csv").string() +
                       " --out /proc/bondlab_diagnosis"),
                   "--out: cannot create directory /proc/bondlab_diagnosis");
}

TEST_F(Robustness, PrepareOnAFullDiskFailsAndWritesNothing) {
  // A file-size limit makes writes fail as a full disk does (EFBIG instead of ENOSPC).
  const auto dir = kWork / "full_prepare";
  fs::create_directories(dir);
  const auto o =
      run("prepare " + kTiny + " --out " + (dir / "sample.h5").string(), "trap \"\" XFSZ; ulimit -f 8;");
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_NE(o.out.find("failed"), std::string::npos) << o.out;
  EXPECT_TRUE(entries(dir).empty()) << joined(entries(dir));
}

TEST_F(Robustness, BiaxialOnAFullDiskFailsAndLeavesNoCompleteDirectory) {
  const auto dir = kWork / "full_biaxial";
  const auto o = run("biaxial --sample " + sample().string() + " --rtb 1kN --out " + dir.string() + kShort,
                     "trap \"\" XFSZ; ulimit -f 16;");
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_FALSE(fs::exists(dir / bondlab::kCompletionMarker));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "results.h5"));
}

TEST_F(Robustness, ACompleteBiaxialRunEndsWithTheMarkerAndNoTemporaries) {
  const auto dir = kWork / "complete_biaxial";
  fs::create_directories(dir);
  write(dir / "results.h5.tmp.999999999.0", "stale");  // no process has this id
  const auto o = run("biaxial --sample " + sample().string() + " --rtb 1kN --out " + dir.string() + kShort);
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(joined(entries(dir)), ".bondlab-complete results.h5 results.xdmf series.csv summary.json ");
  EXPECT_NE(read(dir / bondlab::kCompletionMarker).find("\"summary.json\""), std::string::npos);
}

TEST_F(Robustness, AKilledBiaxialRunLeavesOnlyItsCheckpoint) {
  // Steps count on from the preparation: kill halfway between the first and last recorded step.
  const auto whole = kWork / "whole_biaxial";
  ASSERT_EQ(
      run("biaxial --sample " + sample().string() + " --rtb 1kN --out " + whole.string() + kShort).status, 0);
  std::istringstream rows(read(whole / "series.csv"));
  std::string line;
  std::getline(rows, line);
  std::vector<long long> steps;
  while (std::getline(rows, line)) steps.push_back(std::stoll(line.substr(0, line.find(','))));
  ASSERT_GT(steps.size(), 2u);
  const long long kill = (steps.front() + steps.back()) / 2 + 1;
  const auto dir = kWork / "killed_biaxial";
  const auto o = run("biaxial --sample " + sample().string() + " --rtb 1kN --out " + dir.string() + kShort +
                     " --set biaxial.checkpoint_every=100 --kill-at-step " + std::to_string(kill));
  EXPECT_EQ(o.status, 128 + 9) << o.out;  // SIGKILL
  EXPECT_TRUE(fs::exists(dir / "checkpoint.h5"));
  for (const auto& name : entries(dir)) {  // and its lock, which the next writer takes over
    EXPECT_TRUE(name == "checkpoint.h5" || name.starts_with(".partial.") || name == ".bondlab-lock") << name;
  }
  // A checkpoint damaged afterwards is refused by its seal, not resumed from.
  const auto checkpoint = read(dir / "checkpoint.h5");
  const auto damaged = kWork / "damaged_checkpoint";
  fs::create_directories(damaged);
  write(damaged / "checkpoint.h5", checkpoint.substr(0, checkpoint.size() - 100));
  expect_bad_input(run("biaxial --sample " + sample().string() + " --rtb 1kN --out " + damaged.string() +
                       kShort + " --set biaxial.checkpoint_every=100 --resume"),
                   "the checkpoint file is damaged");
  // The next run in that directory removes what the killed one left and completes.
  const auto again = run("biaxial --sample " + sample().string() + " --rtb 1kN --out " + dir.string() +
                         kShort + " --set biaxial.checkpoint_every=100 --resume");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(joined(entries(dir)), ".bondlab-complete results.h5 results.xdmf series.csv summary.json ");
}

// ---- loaded samples: finite, positive, plausible, inside the walls --------------------------------

TEST_F(Robustness, SampleDiscAtNaNIsRefusedNamingTheDataset) {
  const auto p = altered_sample("nan.h5", [](auto& s) { s.state.particles.x[3] = std::nan(""); });
  expect_bad_input(run("biaxial --sample " + p.string() + " --rtb 1kN --out " + (kWork / "o").string()),
                   p.string() + ": /state/x[3]: not a finite number");
  EXPECT_FALSE(fs::exists(kWork / "o"));
}

TEST_F(Robustness, SampleDiscFarOutsideTheWallsIsRefused) {
  const auto p = altered_sample("far.h5", [](auto& s) { s.state.particles.x[5] = 1e308; });
  expect_bad_input(run("biaxial --sample " + p.string() + " --rtb 1kN --out " + (kWork / "o").string()),
                   "/state/x[5]: disc at x = 1e+308 m lies outside the walls");
}

TEST_F(Robustness, SampleDiscOfOneMetreIsRefused) {
  const auto p = altered_sample("huge.h5", [](auto& s) { s.state.particles.r[0] = 1.0; });
  expect_bad_input(run("biaxial --sample " + p.string() + " --rtb 1kN --out " + (kWork / "o").string()),
                   "/state/r[0]: radius 1 m lies outside the sample's grading");
  const auto q = altered_sample("negative.h5", [](auto& s) { s.state.particles.r[2] = -0.003; });
  expect_bad_input(run("biaxial --sample " + q.string() + " --rtb 1kN --out " + (kWork / "o").string()),
                   "/state/r[2]: radius -0.003 m is not positive");
}

// ---- configuration values out of their physical range ------------------------------------------

struct ConfigCase {
  const char* setting;
  const char* message;
};

TEST_F(Robustness, PrepareRefusesConfigurationValuesOutOfRange) {
  for (const auto& c : {
           ConfigCase{"sample.density=-2650", "sample.density: value -2650 is out of range"},
           ConfigCase{"preparation.pressure=1GPa", "preparation.pressure: value 1e+09 Pa is too large"},
           ConfigCase{"sample.n_discs=3e9", "sample.n_discs: 3000000000 is too large (at most 2147483647)"},
           ConfigCase{"sample.n_discs=1", "sample.n_discs: value 1 is out of range"},
           ConfigCase{"dem.contact_damping=5", "dem.contact_damping: value 5 is out of range"},
           ConfigCase{"dem.local_damping=1", "dem.local_damping: value 1 is out of range"},
           ConfigCase{"biaxial.servo_max_speed=1e300",
                      "biaxial.servo_max_speed: value 1e+300 is out of range"},
           ConfigCase{"biaxial.servo_max_speed=0.1kN", "expected a velocity"},
           ConfigCase{"sample.d_max=2mm", "sample.d_max: value 0.002 is out of range"},
           ConfigCase{"contact.k_n=0", "contact.k_n: value 0 is out of range"},
           ConfigCase{"dem.skin=1e300", "dem.skin: value 1e+300 is out of range"},
           ConfigCase{"sample.width=1e-3", "sample.width: value 0.001 is out of range"},
       }) {
    const auto out = kWork / "config_case.h5";
    const auto o = run("prepare " + kTiny + " --set " + c.setting + " --out " + out.string());
    expect_bad_input(o, c.message);
    EXPECT_FALSE(fs::exists(out)) << c.setting;
  }
}

TEST_F(Robustness, BiaxialRefusesASigma3ThatSqueezesTheDiscs) {
  const auto out = kWork / "sigma3_out";
  expect_bad_input(
      run("biaxial --sample " + sample().string() + " --sigma3 100MPa --rtb 1kN --out " + out.string()),
      "biaxial.sigma3: value 1e+08 Pa is too large for the contact stiffness");
  expect_bad_input(
      run("biaxial --sample " + sample().string() + " --sigma3 -5kPa --rtb 1kN --out " + out.string()),
      "biaxial.sigma3: value -5000 is out of range");
  expect_bad_input(run("biaxial --sample " + sample().string() +
                       " --rtb 1kN --set dem.contact_damping=1000 --out " + out.string()),
                   "dem.contact_damping");
  EXPECT_FALSE(fs::exists(out));
}

// ---- rod data, law files, synth -------------------------------------------------------------------

const std::string kHeader = "test_id,test_type,normal_force_N,displacement_m,force_N\n";

std::string tension_rows(const std::string& f1, const std::string& f2, const std::string& f3) {
  return "T1,tension,0,0," + f1 + "\nT1,tension,0,1e-6," + f2 + "\nT1,tension,0,2e-6," + f3 + "\n";
}

TEST_F(Robustness, CalibrateRefusesImplausibleOrEmptyData) {
  const auto out = kWork / "cal_out";
  const auto huge = kWork / "huge.csv";
  write(huge, kHeader + tension_rows("0", "1e300", "2e300"));
  expect_bad_input(run("calibrate " + huge.string() + " --out " + out.string()),
                   huge.string() + ":3:19: force_N: 1e+300 N is not a plausible force");
  const auto zero = kWork / "zero.csv";
  write(zero, kHeader + tension_rows("0", "0", "0"));
  expect_bad_input(run("calibrate " + zero.string() + " --out " + out.string()),
                   zero.string() + ":2:49: test 'T1': every force is 0");
  const auto nul = kWork / "nul.csv";
  write(nul, kHeader + "T1,tension,0,0,0\nT1,tension,0,1e-6,18" + std::string(1, '\0') + "89.30\n" +
                 "T1,tension,0,2e-6,160\n");
  expect_bad_input(run("calibrate " + nul.string() + " --out " + out.string()),
                   nul.string() + ":3:21: NUL byte");
  const auto no_header = kWork / "no_header.csv";
  write(no_header, tension_rows("0", "80", "160"));
  expect_bad_input(run("calibrate " + no_header.string() + " --out " + out.string()),
                   no_header.string() + ":1:12: no header");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Robustness, CommandLineLawValuesOutOfRangeAreRefused) {
  const auto out = kWork / "cli_law_out";
  expect_bad_input(run("rodtest --law paper-rod --rtb 1e-300N --suite paper --out " + out.string()),
                   "--rtb: R_tb = 1e-300 is outside its plausible range");
  const auto data = kSource / "data/rod/base_law_paper_values.csv";
  expect_bad_input(run("calibrate " + data.string() + " --fix k_t=1e300 --out " + out.string()),
                   "--fix k_t=1e300: k_t = 1e+300 is outside its plausible range");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Robustness, FuzzerFindingsStayFixed) {
  // A sample whose contact dataset claims an absurd extent (was std::length_error).
  const auto sample_finding = kSource / "fuzz/corpus/sample_file/regression_absurd_dataset_size.h5";
  expect_bad_input(
      run("biaxial --sample " + sample_finding.string() + " --rtb 1kN --out " + (kWork / "o").string()),
      "has an impossible size");
  // A law file with invalid UTF-8 on which toml11 read past its buffer.
  const auto law_finding = kSource / "fuzz/corpus/law_toml/regression_toml11_overflow_invalid_utf8.toml";
  expect_bad_input(
      run("rodtest --law " + law_finding.string() + " --suite paper --out " + (kWork / "o").string()),
      "not valid UTF-8");
  EXPECT_FALSE(fs::exists(kWork / "o"));
}

TEST_F(Robustness, CalibrateIntoAnUnwritableDirectoryIsBadInput) {
  const auto data = kSource / "data/rod/base_law_paper_values.csv";
  expect_bad_input(run("calibrate " + data.string() + " --no-plots --out /proc/bondlab_cal"),
                   "--out: cannot create directory /proc/bondlab_cal");
}

TEST_F(Robustness, CalibrateWarnsLoudlyAboutForcesInTheWrongUnit) {
  // force_kN over values written in N: a possible file, but the law is marked with the doubt.
  std::string text = "test_id,test_type,normal_force_kN,displacement_mm,force_kN\n";
  const char* rows[] = {"T1,tension,0,0,0",           "T1,tension,0,0.01,800",
                        "T1,tension,0,0.02,1600",     "T1,tension,0,0.025,2000",
                        "T1,tension,0,0.03,400",      "T1,tension,0,0.04,0",
                        "C1,compression,0,0,0",       "C1,compression,0,0.01,2100",
                        "C1,compression,0,0.02,4200", "C1,compression,0,0.03,6300"};
  for (const char* row : rows) text += std::string(row) + "\n";
  const auto data = kWork / "kn_in_n.csv";
  write(data, text);
  const auto out = kWork / "kn_out";
  const auto o = run("calibrate " + data.string() + " --no-plots --out " + out.string());
  // A possible file: the run succeeds (the fit of these ten samples converges; the law is what
  // they support) and says, on the terminal and in both files, what it doubts.
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string warning = "force_kN: forces up to 6300 (6.3e+06 N) are implausibly large";
  EXPECT_NE(o.out.find("WARNING: " + warning), std::string::npos) << o.out;
  const auto report = read(out / "report.json");
  EXPECT_NE(report.find("\"warnings\""), std::string::npos) << report;
  EXPECT_NE(report.find("\"" + warning), std::string::npos) << report;
  EXPECT_NE(read(out / "law.toml").find("data_warnings = \"" + warning), std::string::npos)
      << read(out / "law.toml");
  EXPECT_TRUE(fs::exists(out / bondlab::kCompletionMarker));
}

TEST_F(Robustness, SynthRefusesNonFiniteNoise) {
  const auto out = kWork / "synth.csv";
  for (const char* option : {"--noise-rel nan", "--noise-rel inf", "--noise-abs -1", "--strength-scatter nan",
                             "--shear-normal-forces nan"}) {
    expect_bad_input(run(std::string("synth --out ") + out.string() + " " + option),
                     "expected a finite number");
    EXPECT_FALSE(fs::exists(out)) << option;
  }
}

TEST_F(Robustness, LawFileValuesOutOfRangeAreRefusedWithTheKey) {
  const std::string head = "format = \"bondlab-law/1\"\nname = \"x\"\n[parameters]\n";
  const auto law_with = [&](const std::string& k_t, const std::string& R_tb) {
    return head + "k_t_N_per_m = " + k_t + "\nk_c_N_per_m = 2.1e8\nk_s_N_per_m = 6e7\nR_tb_N = " + R_tb +
           "\nR_cb_N = inf\nR_s0_N = 3500.0\nm = 1.0\nn = 0.216\nmu = 0.2\n";
  };
  struct LawCase {
    std::string text;
    std::string message;
  };
  for (const auto& c :
       {LawCase{law_with("99999999999999999999", "2100.0"), ":4:15: k_t_N_per_m: integer out of range"},
        LawCase{law_with("1e300", "2100.0"), ":4:15: k_t = 1e+300 is outside its plausible range"},
        LawCase{law_with("8e7", "1e-300"), ":7:10: R_tb = 1e-300 is outside its plausible range"},
        LawCase{law_with("nan", "2100.0"), ":4:15: k_t = nan is outside its plausible range"}}) {
    const auto law = kWork / "law.toml";
    write(law, c.text);
    const auto out = kWork / "rod_out";
    expect_bad_input(run("rodtest --law " + law.string() + " --suite paper --out " + out.string()),
                     law.string() + c.message);
    EXPECT_FALSE(fs::exists(out));
    expect_bad_input(
        run("biaxial --sample " + sample().string() + " --law " + law.string() + " --out " + out.string()),
        law.string() + c.message);
    EXPECT_FALSE(fs::exists(out));
  }
  expect_bad_input(
      run("biaxial --sample " + sample().string() + " --rtb 1e300N --out " + (kWork / "o").string()),
      "R_tb = 1e+300 is outside its plausible range");
}

}  // namespace
