// The specimen-level fit's HTML page (fit_html.hpp) from a fit made up in memory: two measured
// curves, a start point far from them and a fitted point on them, so that every segment's misfit is
// known. The page opened in a browser is checked by tests/html (html_report_specimen); this one
// runs without the DEM (and under the sanitizers).
#include "bondlab/specimen/fit_html.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bondlab/common/svg_plot.hpp"
#include "bondlab/specimen/misfit.hpp"
#include "triaxial_curves.hpp"

namespace {

namespace sp = bondlab::specimen;
namespace cp = bondlab::campaign;

using bondlab::testing::measured_curve;
using bondlab::testing::series_of;

constexpr auto* count = &bondlab::testing::occurrences;

TEST(SpecimenFitPage, ColoursEachSegmentByItsMisfitAndShowsTheIntervalsAndTheHistory) {
  sp::SpecimenSetup setup;
  setup.measured_file = "measured.csv";
  setup.campaign_file = "specimens.toml";
  setup.curves = {measured_curve(50e3), measured_curve(100e3)};
  setup.free = {sp::FreeParameter{"rtb", 300.0, 2000.0, false, "N"}};
  setup.base.seeds = {1, 2};
  // Replicates ±2 kPa, ±1e-4 about the measured curves: the fitted point's mean is the measured
  // curve (z = 0 everywhere); the start point lies 20 kPa and 2e-3 off (z far above 1).
  std::vector<sp::CurveSet> fitted, start;
  for (const auto& c : setup.curves) {
    fitted.push_back({c.sigma3, {series_of(c, 2e3, 1e-4), series_of(c, -2e3, -1e-4)}});
    start.push_back({c.sigma3, {series_of(c, 22e3, 2.1e-3), series_of(c, 18e3, 1.9e-3)}});
  }
  sp::FitResult fit;
  fit.noise = sp::estimate_noise(setup.curves, fitted, setup.residual_window);
  const auto before = sp::misfit(setup.curves, start, fit.noise, setup.residual_window);
  const auto after = sp::misfit(setup.curves, fitted, fit.noise, setup.residual_window);
  ASSERT_EQ(after.terms, 16u);  // q and ε_v in four segments of two curves
  for (const auto& s : before.segments)
    if (s.segment != bondlab::campaign::TriaxialSegment::all) {
      ASSERT_GT(std::min(s.z2_q, s.z2_volumetric), 4.0) << to_string(s.segment);
    }
  fit.evaluations = {{0, 0, {0.5}, {1150.0}, true, "", before.objective, before},
                     {0, 1, {0.9}, {1830.0}, false, "consolidation did not reach equilibrium", 1e30, {}},
                     {1, 0, {0.2}, {640.0}, true, "", after.objective, after}};
  fit.start = 0;
  fit.best = 2;
  fit.population = 2;
  sp::Estimates estimates;
  estimates.method = "local quadratic fit";
  estimates.estimate_from = "minimum of the quadratic";
  estimates.interval = true;
  estimates.value = {640.0};
  estimates.sd = {51.0};
  estimates.low95 = {540.0};
  estimates.high95 = {740.0};
  estimates.at_bound = {false};
  estimates.correlation = {{1.0}};
  estimates.points = 2;

  const auto page = sp::specimen_fit_html({setup, fit, estimates, start, fitted, before, after, ""});
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  // A q and an ε_v plot per σ3, each with the measured, start and fitted curves.
  EXPECT_EQ(count(page, "class=\"plot specimen-q\""), 2u);
  EXPECT_EQ(count(page, "class=\"plot specimen-volumetric\""), 2u);
  EXPECT_EQ(count(page, "class=\"series model-fitted\""), 4u);
  EXPECT_EQ(count(page, "class=\"series model-start\""), 4u);
  // 2 curves × (q, ε_v) × (start, fitted) × 4 segments, the fitted ones green (within the noise)
  // and none of the start point's.
  EXPECT_EQ(count(page, "class=\"misfit-strip\""), 4u);
  EXPECT_EQ(count(page, "<g class=\"misfit-segment\""), 32u);
  EXPECT_EQ(count(page, "data-point=\"fitted\""), 16u);
  EXPECT_EQ(count(page, "fill=\"#66bb6a\""), 16u);
  const auto& peak = before.segments[1];
  ASSERT_EQ(peak.segment, bondlab::campaign::TriaxialSegment::peak);
  EXPECT_NE(page.find("data-point=\"start\" data-segment=\"peak\" data-z=\"" +
                      bondlab::svg::format_number(std::sqrt(peak.z2_q), 6) + "\""),
            std::string::npos);
  // The fitted value with its interval, said to be a confidence interval.
  EXPECT_NE(page.find("<td>640 N</td><td>540</td><td>740</td>"), std::string::npos);
  EXPECT_NE(page.find("data-confidence=\"1\""), std::string::npos);
  // rmse before and after: a row per segment and curve (and "all"), 20 kPa before, 0 after.
  EXPECT_EQ(count(page, "<tr class=\"segment\">"), 8u);
  EXPECT_EQ(count(page, "<tr class=\"all\">"), 2u);
  EXPECT_NE(page.find("<td>20</td><td>0</td>"), std::string::npos);
  // The history: generation 0 with its failed candidate, generation 1 the best.
  EXPECT_NE(
      page.find("<td>0</td><td>2</td><td>1</td><td>" + bondlab::svg::format_number(before.objective, 5)),
      std::string::npos);
  EXPECT_NE(page.find("<td>1</td><td>1</td><td>0</td><td>" + bondlab::svg::format_number(after.objective, 5)),
            std::string::npos);
  EXPECT_EQ(count(page, "class=\"plot history\""), 1u);
}

}  // namespace
