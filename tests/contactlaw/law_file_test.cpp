#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::contactlaw {
namespace {

const char* const kValid = R"(format = "bondlab-law/1"
name = "hand-written"
[parameters]
k_t_kN_per_mm = 80.0
k_c_N_per_m = 2.1e8
k_s_MN_per_m = 60
R_tb_kN = 2.1
R_cb_N = inf
R_s0_N = 3500
m = 1.0
n = 0.216
mu = 0.2
[provenance]
source = "typed by hand"
)";

TEST(LawFile, ReadsUnitsFromKeyNames) {
  const auto law = parse_law(kValid, "law.toml");
  EXPECT_EQ(law.name, "hand-written");
  EXPECT_DOUBLE_EQ(law.parameters.k_t, 8.0e7);
  EXPECT_DOUBLE_EQ(law.parameters.k_s, 6.0e7);
  EXPECT_DOUBLE_EQ(law.parameters.R_tb, 2100.0);
  EXPECT_TRUE(std::isinf(law.parameters.R_cb));
  EXPECT_EQ(law.provenance.at("source"), "typed by hand");
}

TEST(LawFile, RoundTripIsExact) {
  LawFile law{"round",
              "trip \"quoted\"",
              paper_rod(),
              {{"shear_softening", {{"delta_soft", 1.234567890123e-5}}},
               {"strength_scatter", {{"distribution", 1.0}, {"modulus", 7.25}, {"seed", 42.0}}}},
              {{"fitted", "yes"}}};
  law.parameters.n = 0.21600000000000003;
  law.parameters.R_s0 = 3499.9999999999995;
  const auto dir = std::filesystem::temp_directory_path() / ("bondlab_law_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_law_file(dir / "law.toml", law);
  const auto back = read_law_file(dir / "law.toml");
  EXPECT_EQ(back.parameters, law.parameters);
  EXPECT_EQ(back.name, law.name);
  EXPECT_EQ(back.description, law.description);
  EXPECT_EQ(back.effects, law.effects);
  EXPECT_EQ(back.provenance, law.provenance);
  // A choice is written by its name.
  EXPECT_NE(format_law(law).find("distribution = \"weibull\""), std::string::npos) << format_law(law);
  std::filesystem::remove_all(dir);
}

void expect_error(const std::string& text, std::size_t line, const std::string& fragment) {
  try {
    (void)parse_law(text, "bad.toml");
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& error) {
    EXPECT_EQ(error.where().file, "bad.toml");
    if (line > 0) {
      EXPECT_EQ(error.where().line, line) << error.what();
    }
    EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
  }
}

TEST(LawFile, ErrorsNameTheLineAndTheProblem) {
  std::string text = kValid;
  expect_error(std::string(kValid).replace(text.find("R_tb_kN"), 7, "R_tb_kg"), 7,
               "unknown parameter key 'R_tb_kg'");
  expect_error(std::string(kValid).replace(text.find("n = 0.216"), 9, "n = 2.0"), 0, "n must lie in [0, 1]");
  expect_error(std::string(kValid).replace(text.find("mu = 0.2"), 8, "mu = \"x\""), 12, "expected a number");
  expect_error(std::string(kValid).replace(text.find("m = 1.0\n"), 8, ""), 0, "lacks m");
  expect_error(std::string(kValid).replace(text.find("bondlab-law/1"), 13, "other/2"), 1, "format");
  expect_error(std::string(kValid).replace(text.find("m = 1.0\n"), 0, "R_s0_kN = 3.5\n"), 0,
               "R_s0 given twice");
  expect_error(std::string(kValid).replace(text.find("[parameters]"), 12, "[parameters"), 3, "syntax");
  expect_error("name = \"x\"\n", 0, "format");
  expect_error("colour = \"red\"\n" + std::string(kValid), 1, "unknown key 'colour'");
}

TEST(LawFile, ResolvesPresetsAndRequiresRtbForTheDemPreset) {
  EXPECT_EQ(resolve_law("paper-rod", std::nullopt).parameters, paper_rod());
  EXPECT_EQ(resolve_law("paper-dem", 1000.0).parameters, paper_dem(1000.0));
  EXPECT_THROW((void)resolve_law("paper-dem", std::nullopt), InputError);
  EXPECT_THROW((void)resolve_law("/nonexistent/law.toml", std::nullopt), InputError);
  EXPECT_DOUBLE_EQ(resolve_law("paper-rod", 1500.0).parameters.R_tb, 1500.0);
}

// Effects in a law file: unknown names, parameters, choices and values outside their bounds are
// refused at their key's line, as are combinations the effect checks (a Weibull without modulus).
TEST(LawFile, EffectTablesAreCheckedAtTheirKeys) {
  const std::string head =
      "format = \"bondlab-law/1\"\nname = \"x\"\n[parameters]\nk_t_N_per_m = 8e7\nk_c_N_per_m = 2.1e8\n"
      "k_s_N_per_m = 6e7\nR_tb_N = 2100\nR_cb_N = inf\nR_s0_N = 3500\nm = 1\nn = 0.216\nmu = 0.2\n";
  expect_error(head + "[effects.no_such]\nx = 1\n", 13, "unknown effect 'no_such'");
  expect_error(head + "[effects.strength_scatter]\ncv = -0.1\n", 14,
               "effects.strength_scatter.cv = -0.1 lies outside");
  expect_error(head + "[effects.strength_scatter]\ndistribution = \"gauss\"\n", 14,
               "expected one of \"lognormal\", \"weibull\"");
  expect_error(head + "[effects.strength_scatter]\ndistribution = \"weibull\"\n", 13, "modulus must be > 0");
  expect_error(head + "[effects.rolling_friction]\nmu_r = 0.1\nspeed = 2\n", 15,
               "effects.rolling_friction.speed: no such parameter");
}

}  // namespace
}  // namespace bondlab::contactlaw
