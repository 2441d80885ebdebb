// The campaign library's plan: a campaign file becomes its runs (axes outermost first, overrides
// where the axis values match, --set on every run), and malformed files are refused naming the
// file, line and key.
#include "bondlab/campaign/plan.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "bondlab/common/input_error.hpp"

namespace {

namespace fs = std::filesystem;
namespace cp = bondlab::campaign;

const fs::path kWork =
    fs::path(BONDLAB_BINARY_DIR) / "tests" / "campaign" / ("plan." + std::to_string(::getpid()));

fs::path write(const std::string& name, const std::string& text) {
  fs::create_directories(kWork);
  const auto path = kWork / name;
  std::ofstream(path) << text;
  return path;
}

const std::string kHead = std::string("format = \"bondlab-campaign/1\"\n[sample]\nconfig = \"") +
                          BONDLAB_SOURCE_DIR + "/data/dem/paper.toml\"\nseeds = [4, 7]\n";

bool has(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

TEST(CampaignPlan, AxesSeedsAndOverridesMakeTheRuns) {
  const auto file =
      write("plan.toml", kHead +
                             "[run]\nset = [\"biaxial.max_axial_strain=0.05\"]\n"
                             "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"200kPa\"]\n"
                             "[[axis]]\nkey = \"rtb\"\nvalues = [\"0kN\", \"1kN\", \"2kN\"]\n"
                             "[[override]]\nwhen = { rtb = \"0kN\" }\nset = [\"dem.local_damping=0.5\"]\n");
  const auto plan = cp::load_plan(file, {"dem.time_step_safety=0.1"}, {});
  ASSERT_EQ(plan.axes.size(), 2u);
  EXPECT_EQ(plan.axes[0].key, "biaxial.sigma3");
  EXPECT_DOUBLE_EQ(plan.axes[0].values[1].si, 200e3);
  EXPECT_DOUBLE_EQ(plan.axes[1].values[2].si, 2000.0);
  ASSERT_EQ(plan.seeds, (std::vector<std::uint64_t>{4, 7}));
  ASSERT_EQ(plan.runs.size(), 2u * 2u * 3u);  // seeds x sigma3 x rtb
  std::size_t damped = 0;
  for (const auto& run : plan.runs) {
    EXPECT_TRUE(has(run.overrides, "biaxial.max_axial_strain=0.05")) << run.name;
    EXPECT_TRUE(has(run.overrides, "dem.time_step_safety=0.1")) << run.name;
    ASSERT_TRUE(run.R_tb.has_value());
    const bool unbonded = *run.R_tb == 0.0;
    EXPECT_EQ(has(run.overrides, "dem.local_damping=0.5"), unbonded) << run.name;
    damped += unbonded ? 1 : 0;
  }
  EXPECT_EQ(damped, 4u);
  // Names are unique: each run has a directory of its own.
  std::vector<std::string> names;
  for (const auto& run : plan.runs) names.push_back(run.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

TEST(CampaignPlan, EffectsOfTheRunsLawAndEffectAxes) {
  const auto file = write(
      "effects.toml", kHead +
                          "[run]\nrtb = \"1kN\"\neffects = { rolling_friction = { k_r = 500.0 }, "
                          "strength_scatter = { distribution = \"weibull\", modulus = 6 } }\n"
                          "[[axis]]\nkey = \"effects.rolling_friction.mu_r\"\nvalues = [0.0, 0.05, 0.1]\n");
  const auto plan = cp::load_plan(file, {}, {});
  ASSERT_EQ(plan.runs.size(), 2u * 3u);
  ASSERT_TRUE(plan.axes[0].is_effect());
  EXPECT_EQ(plan.axes[0].label, "mu_r");
  for (const auto& run : plan.runs) {
    EXPECT_EQ(run.effects.at("rolling_friction").at("k_r"), 500.0);
    EXPECT_EQ(run.effects.at("rolling_friction").at("mu_r"), plan.axes[0].values[run.values[0]].si);
    EXPECT_EQ(run.effects.at("strength_scatter").at("distribution"), 1.0);  // "weibull", by its index
    EXPECT_EQ(run.effects.at("strength_scatter").at("modulus"), 6.0);
  }
  EXPECT_DOUBLE_EQ(plan.axes[0].values[2].si, 0.1);
}

// The message of the InputError thrown by load_plan on `text`.
std::string error_of(const std::string& text) {
  try {
    (void)cp::load_plan(write("bad.toml", text), {}, {});
  } catch (const bondlab::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CampaignPlan, MalformedFilesNameFileLineAndKey) {
  const auto bad_seed = error_of(std::string("format = \"bondlab-campaign/1\"\n[sample]\nseeds = [1, 1]\n"));
  EXPECT_NE(bad_seed.find("bad.toml:3:"), std::string::npos) << bad_seed;
  EXPECT_NE(bad_seed.find("seed 1 twice"), std::string::npos) << bad_seed;
  const auto unknown = error_of(kHead + "[run]\nspeed = 3\n");
  EXPECT_NE(unknown.find("speed"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("bad.toml:"), std::string::npos) << unknown;
  const auto format = error_of("format = \"other/1\"\n");
  EXPECT_NE(format.find("bondlab-campaign/1"), std::string::npos) << format;
  const auto axis = error_of(kHead +
                             "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\"]\n[[axis]]\nkey = "
                             "\"sigma3\"\nvalues = [\"60kPa\"]\n");
  EXPECT_NE(axis.find("twice"), std::string::npos) << axis;
  const auto when =
      error_of(kHead + "[[override]]\nwhen = { rtb = \"0kN\" }\nset = [\"dem.local_damping=0.5\"]\n");
  EXPECT_NE(when.find("'rtb' is not an axis"), std::string::npos) << when;
  const auto effect = error_of(kHead + "[run]\nrtb = \"1kN\"\neffects = { no_such = { x = 1 } }\n");
  EXPECT_NE(effect.find("unknown effect 'no_such'"), std::string::npos) << effect;
  EXPECT_NE(effect.find("bad.toml:7:"), std::string::npos) << effect;
  const auto parameter = error_of(
      kHead + "[run]\nrtb = \"1kN\"\n[[axis]]\nkey = \"effects.rolling_friction.speed\"\nvalues = [1]\n");
  EXPECT_NE(parameter.find("has no parameter 'speed'"), std::string::npos) << parameter;
}

TEST(CampaignPlan, AnAxisOfPointsSetsSeveralKeysTogether) {
  const auto file =
      write("points.toml", kHead +
                               "[[axis]]\nname = \"candidate\"\nkeys = [\"rtb\", \"contact.mu\", "
                               "\"effects.rolling_friction.mu_r\"]\n"
                               "values = [[\"1kN\", 0.4, 0.01], [\"2.5kN\", \"0.6\", 0.02]]\n"
                               "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"200kPa\"]\n"
                               "[[override]]\nwhen = { candidate = 1 }\nset = [\"dem.local_damping=0.5\"]\n");
  const auto plan = cp::load_plan(file, {}, {});
  ASSERT_EQ(plan.runs.size(), 2u * 2u * 2u);  // seeds x points x sigma3
  ASSERT_TRUE(plan.axes[0].is_points());
  EXPECT_EQ(plan.axes[0].column, "candidate");
  for (const auto& run : plan.runs) {
    const bool second = run.values[0] == 1;
    ASSERT_TRUE(run.R_tb.has_value());
    EXPECT_DOUBLE_EQ(*run.R_tb, second ? 2500.0 : 1000.0) << run.name;
    EXPECT_TRUE(has(run.overrides, second ? "contact.mu=0.6" : "contact.mu=0.4")) << run.name;
    EXPECT_DOUBLE_EQ(run.effects.at("rolling_friction").at("mu_r"), second ? 0.02 : 0.01) << run.name;
    EXPECT_EQ(has(run.overrides, "dem.local_damping=0.5"), second) << run.name;
    EXPECT_EQ(run.name.rfind(second ? "candidate-1_sigma3-" : "candidate-0_sigma3-", 0), 0u) << run.name;
  }
  // A point of the wrong length, and a key that two axes set, are named.
  try {
    (void)cp::load_plan(
        write("short.toml", kHead + "[run]\nrtb = \"1kN\"\n[[axis]]\nname = \"candidate\"\n"
                                    "keys = [\"contact.mu\", \"dem.local_damping\"]\nvalues = [[0.5]]\n"),
        {}, {});
    ADD_FAILURE() << "a point with one value for two keys was accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("one per key"), std::string::npos) << error.what();
  }
  try {
    (void)cp::load_plan(
        write("twice.toml", kHead + "[[axis]]\nkey = \"rtb\"\nvalues = [\"1kN\"]\n[[axis]]\n"
                                    "name = \"candidate\"\nkeys = [\"rtb\"]\nvalues = [[\"2kN\"]]\n"),
        {}, {});
    ADD_FAILURE() << "rtb set by two axes was accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("set by two axes"), std::string::npos) << error.what();
  }
}

}  // namespace
