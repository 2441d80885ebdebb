// The loading paths of `rodtest --path FILE.toml` (bondlab-path/1, contactlaw/rod_path.hpp): every
// bad file is refused at file:line:column with what was expected, and end to end with exit code 2
// before anything is written. Its fuzz target is fuzz/rod_path_fuzz.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>

#include "../support/run_logged.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/rod_path.hpp"

namespace {

namespace fs = std::filesystem;
using bondlab::contactlaw::parse_path;

const std::string kHead = "format = \"bondlab-path/1\"\n";

struct BadPath {
  const char* what;
  std::string text;
  std::string where_and_why;  // "path.toml:LINE:COLUMN: ..." (a prefix of the message)
};

class PathInput : public ::testing::TestWithParam<BadPath> {};

// "a NaN target (a TOML literal)" -> "a_NaN_target__a_TOML_literal_": CTest names the cases by it.
std::string case_name(const ::testing::TestParamInfo<BadPath>& info) {
  std::string name = info.param.what;
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

TEST_P(PathInput, IsRefusedAtItsLineAndColumn) {
  const auto& bad = GetParam();
  try {
    (void)parse_path(bad.text, "path.toml");
    ADD_FAILURE() << bad.what << ": accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(std::string(error.what()).rfind(bad.where_and_why, 0), 0u)
        << bad.what << ":\n  got      " << error.what() << "\n  expected " << bad.where_and_why;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, PathInput,
    ::testing::Values(
        BadPath{"empty file", "", "path.toml:1:1: expected format = \"bondlab-path/1\""},
        BadPath{"other format", "format = \"bondlab-path/2\"\n", "path.toml:1:1: expected format"},
        BadPath{"no segment", kHead + "name = \"p\"\n",
                "path.toml:1:1: a path needs at least one [[segment]]"},
        BadPath{"TOML syntax", kHead + "[[segment]\nsteps = 1\n", "path.toml:2:"},
        BadPath{"invalid UTF-8", kHead + "name = \"\xC3\"\n", "path.toml:2:9: not valid UTF-8"},
        BadPath{
            "a degree controlled twice",
            kHead + "[[segment]]\nsteps = 2\nnormal = { force = \"1kN\" }\nnormal = { force = \"2kN\" }\n",
            "path.toml:5:"},
        BadPath{"unknown degree", kHead + "[[segment]]\nsteps = 2\ntwist = { displacement = \"1rad\" }\n",
                "path.toml:4:9: segment[0].twist: unknown degree of freedom"},
        BadPath{"displacement and force",
                kHead + "[[segment]]\nsteps = 2\nshear = { displacement = \"1mm\", force = \"1kN\" }\n",
                "path.toml:4:9: segment[0].shear: control one quantity"},
        BadPath{"missing steps", kHead + "[[segment]]\nshear = { displacement = \"1mm\" }\n",
                "path.toml:2:1: segment[0]: missing steps"},
        BadPath{"zero steps", kHead + "[[segment]]\nsteps = 0\n",
                "path.toml:3:9: segment[0].steps: expected an integer from 1 to 10000000"},
        BadPath{"steps as a float", kHead + "[[segment]]\nsteps = 2.5\n",
                "path.toml:3:9: segment[0].steps: expected an integer"},
        BadPath{"a length for a rotation",
                kHead + "[[segment]]\nsteps = 2\nrotation = { displacement = \"1mm\" }\n",
                "path.toml:4:29: segment[0].rotation.displacement: '1mm':"},
        BadPath{"a pressure for a force", kHead + "[[segment]]\nsteps = 2\nnormal = { force = \"4kPa\" }\n",
                "path.toml:4:20: segment[0].normal.force:"},
        BadPath{"a NaN target (a TOML literal)", kHead + "[[segment]]\nsteps = 2\nnormal = { force = nan }\n",
                "path.toml:4:20: segment[0].normal.force: expected a finite quantity"},
        BadPath{"an infinite target", kHead + "[[segment]]\nsteps = 2\nshear = { displacement = -inf }\n",
                "path.toml:4:26: segment[0].shear.displacement: expected a finite quantity"},
        BadPath{"an infinite mean radius", kHead + "mean_radius = inf\n[[segment]]\nsteps = 1\n",
                "path.toml:2:15: mean_radius: expected a finite quantity"},
        BadPath{"a negative mean radius", kHead + "mean_radius = \"-5mm\"\n[[segment]]\nsteps = 1\n",
                "path.toml:2:15: mean_radius must be positive"},
        BadPath{"unknown test type", kHead + "test_type = \"bending\"\n[[segment]]\nsteps = 1\n",
                "path.toml:2:13: test_type: expected tension, compression, shear, torsion or shear_torsion"},
        BadPath{"unknown key", kHead + "steps = 3\n[[segment]]\nsteps = 1\n",
                "path.toml:2:9: unknown or malformed key 'steps'"},
        BadPath{"a segment that is not a table", kHead + "segment = [1]\n",
                "path.toml:2:12: segment[0]: expected a table"}),
    case_name);

// End to end: exit 2, the file's line and column in the message, no output directory.
TEST(PathInputCli, ABadPathFileStopsTheRodTestBeforeAnythingIsWritten) {
  const fs::path work = fs::temp_directory_path() / ("bondlab_path_input." + std::to_string(::getpid()));
  bondlab::testing::reset_directory(work);
  std::ofstream(work / "bad.toml") << kHead << "[[segment]]\nsteps = 2\nnormal = { force = nan }\n";
  const auto out = work / "out";
  const auto run = [&](const fs::path& path) {
    return bondlab::testing::run_logged(std::string(BONDLAB_EXECUTABLE) + " rodtest --path " + path.string() +
                                            " --out " + out.string() + " --no-plots",
                                        work / "log.txt");
  };
  const auto bad = run(work / "bad.toml");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("bad.toml:4:20: segment[0].normal.force: expected a finite quantity"),
            std::string::npos)
      << bad.out;
  EXPECT_FALSE(fs::exists(out));
  const auto missing = run(work / "missing.toml");
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("missing.toml"), std::string::npos) << missing.out;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(work);
}

}  // namespace
