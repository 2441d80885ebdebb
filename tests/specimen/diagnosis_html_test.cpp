// The specimen diagnosis's HTML page (diagnosis_html.hpp) from a diagnosis made up in memory: two
// measured curves, a base law far from them and a final model (one effect named) on them, so that
// every segment's misfit is known; and the same without an effect named. The page opened in a
// browser is checked by tests/html (html_report_specimen_diagnosis); this one runs without the DEM
// (and under the sanitizers).
#include "bondlab/specimen/diagnosis_html.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bondlab/common/svg_plot.hpp"
#include "bondlab/specimen/features.hpp"
#include "bondlab/specimen/misfit.hpp"
#include "triaxial_curves.hpp"

namespace {

namespace sp = bondlab::specimen;

using bondlab::testing::measured_curve;
using bondlab::testing::series_of;

constexpr auto* count = &bondlab::testing::occurrences;

struct MadeUp {
  sp::SpecimenSetup setup;
  sp::SpecimenDiagnosis d;
};

// Replicates ±2 kPa, ±1e-4 about the measured curves for the final model (z = 0 everywhere), 20 kPa
// and 2e-3 off for the base law (z far above 2 everywhere).
MadeUp made_up(bool effect_named) {
  MadeUp m;
  m.setup.measured_file = "measured.csv";
  m.setup.campaign_file = "specimens.toml";
  m.setup.curves = {measured_curve(50e3), measured_curve(100e3)};
  m.setup.free = {sp::FreeParameter{"rtb", 300.0, 2000.0, false, "N"}};
  m.setup.base.seeds = {1, 2};
  for (const auto& c : m.setup.curves) {
    m.d.final_model.curves.push_back({c.sigma3, {series_of(c, 2e3, 1e-4), series_of(c, -2e3, -1e-4)}});
    m.d.base.curves.push_back({c.sigma3, {series_of(c, 22e3, 2.1e-3), series_of(c, 18e3, 1.9e-3)}});
  }
  m.d.noise = sp::estimate_noise(m.setup.curves, m.d.final_model.curves, m.setup.residual_window);
  m.d.base.keys = {"rtb"};
  m.d.base.values = {1150.0};
  m.d.base.misfit = sp::misfit(m.setup.curves, m.d.base.curves, m.d.noise, m.setup.residual_window);
  sp::CandidateResult selected;
  selected.effect = "bond_rolling";
  selected.ok = true;
  selected.keys = {"rtb", "effects.bond_rolling.k_r"};
  selected.values = {800.0, 4000.0};
  selected.extra_parameters = 1;
  selected.at_top = {68.6, 50e3, bondlab::campaign::TriaxialSegment::softening, true};
  selected.identifiable = true;
  selected.selected = effect_named;
  selected.evaluations = 5;
  sp::CandidateResult weak = selected;
  weak.effect = "rolling_friction";
  weak.keys = {"rtb", "effects.rolling_friction.k_r", "effects.rolling_friction.mu_r"};
  weak.values = {1150.0, 0.0, 0.0};
  weak.extra_parameters = 2;
  weak.at_top = {0.4, 100e3, bondlab::campaign::TriaxialSegment::peak, false};
  weak.identifiable = false;
  weak.selected = false;
  if (effect_named) {
    m.d.final_model.effects = {"bond_rolling"};
    m.d.final_model.keys = selected.keys;
    m.d.final_model.values = selected.values;
    m.d.final_model.misfit =
        sp::misfit(m.setup.curves, m.d.final_model.curves, m.d.noise, m.setup.residual_window);
    m.d.missing_effects = {"bond_rolling"};
  } else {
    m.d.final_model = m.d.base;
  }
  selected.objective = m.d.final_model.misfit.objective;
  selected.delta_objective = selected.objective - m.d.base.misfit.objective;
  selected.delta_bic = selected.delta_objective + std::log(16.0);
  weak.objective = m.d.base.misfit.objective;
  weak.delta_bic = 2.0 * std::log(16.0);
  m.d.candidates = {selected, weak};
  m.d.not_identifiable = {"rolling_friction"};
  for (std::size_t k = 0; k < m.setup.curves.size(); ++k) {
    m.d.base_features.push_back(
        sp::compare_features(m.setup.curves[k], m.d.base.curves[k].replicates, m.setup.residual_window));
    m.d.final_features.push_back(sp::compare_features(m.setup.curves[k], m.d.final_model.curves[k].replicates,
                                                      m.setup.residual_window));
  }
  m.d.verdict = effect_named ? "Missing effect: bond_rolling (made up)." : "No missing effect (made up).";
  m.d.dem_runs = 40;
  return m;
}

TEST(SpecimenDiagnosisPage, ShowsTheBaseLawAndTheFinalModelWhereTheyFailAndTheCandidates) {
  const auto m = made_up(true);
  ASSERT_EQ(m.d.base.misfit.terms, 16u);
  const auto page = sp::specimen_diagnosis_html(m.d, m.setup);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(
      page.find("id=\"verdict\" data-missing=\"bond_rolling\" data-not-identifiable=\"rolling_friction\""),
      std::string::npos);
  EXPECT_NE(page.find("Missing effect: bond_rolling (made up).</p>"), std::string::npos);
  // A q and an ε_v plot per σ3, each with the measured, base and final curves.
  EXPECT_EQ(count(page, "class=\"plot specimen-q\""), 2u);
  EXPECT_EQ(count(page, "class=\"plot specimen-volumetric\""), 2u);
  EXPECT_EQ(count(page, "class=\"series model-base\""), 4u);
  EXPECT_EQ(count(page, "class=\"series model-final\""), 4u);
  // 2 curves × (q, ε_v) × (base, final) × 4 segments, the final ones green (within the noise).
  EXPECT_EQ(count(page, "class=\"misfit-strip\""), 4u);
  EXPECT_EQ(count(page, "<g class=\"misfit-segment\""), 32u);
  EXPECT_EQ(count(page, "data-point=\"final\""), 16u);
  EXPECT_EQ(count(page, "fill=\"#66bb6a\""), 16u);
  const auto& peak = m.d.base.misfit.segments[1];
  ASSERT_EQ(peak.segment, bondlab::campaign::TriaxialSegment::peak);
  EXPECT_NE(page.find("data-point=\"base\" data-segment=\"peak\" data-z=\"" +
                      bondlab::svg::format_number(std::sqrt(peak.z2_q), 6) + "\""),
            std::string::npos);
  // Every segment of the base law beyond the scatter (q and ε_v: 16), none of the final model's.
  const auto base_list = page.substr(page.find("id=\"beyond-base\""),
                                     page.find("id=\"beyond-final\"") - page.find("id=\"beyond-base\""));
  EXPECT_EQ(count(base_list, "<li "), 16u);
  EXPECT_NE(page.find("id=\"beyond-final\"><p>nowhere</p>"), std::string::npos);
  // The candidates, selected and not identifiable; the features, 8 per σ3, the base law's flagged.
  EXPECT_EQ(count(page, "<tr class=\"selected\">"), 1u);
  EXPECT_EQ(count(page, "<tr class=\"not-identifiable\">"), 1u);
  EXPECT_NE(page.find("<td class=\"text\">no: within the scatter</td>"), std::string::npos);
  EXPECT_EQ(count(page, "<tr class=\"flagged\">") + count(page, "<tr class=\"feature\">"), 16u);
  EXPECT_GE(count(page, "<tr class=\"flagged\">"), 4u);
  EXPECT_NE(page.find("<th>final mean ± sd</th>"), std::string::npos);
}

TEST(SpecimenDiagnosisPage, WithoutAnEffectNamedShowsTheBaseLawAlone) {
  const auto m = made_up(false);
  const auto page = sp::specimen_diagnosis_html(m.d, m.setup);
  EXPECT_NE(page.find("id=\"verdict\" data-missing=\"\""), std::string::npos);
  EXPECT_EQ(count(page, "class=\"series model-base\""), 4u);
  EXPECT_EQ(count(page, "model-final"), 0u);
  EXPECT_EQ(count(page, "<g class=\"misfit-segment\""), 16u);
  EXPECT_EQ(page.find("id=\"beyond-final\""), std::string::npos);
  EXPECT_EQ(page.find("<th>final mean ± sd</th>"), std::string::npos);
  EXPECT_EQ(count(page, "<tr class=\"selected\">"), 0u);
}

}  // namespace
