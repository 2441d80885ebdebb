// The biaxial protocol's answers are physics, not numerics: on a small sample, an unbonded
// assembly has no cohesion, halving the loading rate changes the strength little, and the servo
// holds σ3. (The full-size convergence study is scripts/dem_convergence.py; docs/dem.md.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/preparation.hpp"
#include "bondlab/dem/setup.hpp"

namespace bondlab::dem {
namespace {

// 400 discs in a 120 mm wide box: the smallest sample whose strength is repeatable to a few
// percent (the sample-to-sample scatter of a few hundred discs is about 5 % in q).
const Sample& small_sample() {
  static const Sample sample = [] {
    Config c = default_config();
    c.n_discs = 400;
    c.width = 0.12;
    c.layers = 3;
    c.threads = 1;
    return prepare_sample(c);
  }();
  return sample;
}

BiaxialSummary run_test(double sigma3, double R_tb, double strain, double inertial_number,
                        std::vector<SeriesRow>* series = nullptr, const Sample* sample = nullptr,
                        double contact_damping = 0.0) {
  const Sample& tested = sample != nullptr ? *sample : small_sample();
  Config c = test_config(tested.config);
  c.threads = 1;
  c.contact_damping = contact_damping;
  c.sigma3 = sigma3;
  c.max_axial_strain = strain;
  c.inertial_number = inertial_number;
  c.checkpoint_every = 0;
  BiaxialRun run;
  run.config = c;
  run.law = {"paper-dem", "", dem_parameters(c, R_tb), {}, {}};
  run.law_origin = "test";
  const auto result = run_biaxial(tested, run);
  if (series != nullptr) *series = result.series;
  return summarize(result, c.max_inertial_number, c.max_unbalanced_force_ratio);
}

// Mohr–Coulomb through two (s, t) points: t = c cos φ + s sin φ.
struct Envelope {
  double c, phi_deg;
};
Envelope envelope(double s1, double t1, double s2, double t2) {
  const double sin_phi = (t2 - t1) / (s2 - s1);
  const double phi = std::asin(sin_phi);
  return {(t1 - s1 * sin_phi) / std::cos(phi), phi * 180.0 / std::numbers::pi};
}

TEST(DemQuasiStatic, UnbondedSampleHasNoCohesionAndTheServoHoldsSigma3) {
  // To 10 % axial strain: at 5 % this loose sample is still hardening (φ = 10.3° from the mean q
  // over 3-5 %), over 8-10 % it is at its critical state.
  std::vector<SeriesRow> low_series, high_series;
  const auto low = run_test(50e3, 0.0, 0.10, 1e-4, &low_series);
  const auto high = run_test(200e3, 0.0, 0.10, 1e-4, &high_series);
  // Residual strength (mean q over the last 2 %): t = q, s = p = σ3 + q.
  const auto e = envelope(50e3 + low.residual_q, low.residual_q, 200e3 + high.residual_q, high.residual_q);
  std::printf("unbonded residual envelope: c = %.2f kPa, phi = %.2f deg\n", e.c / 1e3, e.phi_deg);
  // 2D discs, μ = 0.5, no rolling resistance: φ* ≈ 15–16° at the critical state (docs/dem.md). One
  // sample of 400 discs is one realisation: over six samples (sample.seed 1-6, this test's settings)
  // the residual envelope at 10 % gave φ = 15.5, 15.6, 15.4, 14.6, 15.1, 11.9° (standard deviation
  // 1.4°) and c = 3.6, 2.2, 1.4, -2.1, -3.0, 6.5 kPa (3.5 kPa). Hence φ* within twice that scatter,
  // and c = 0 within twice its scatter: a frictional material.
  EXPECT_GT(e.phi_deg, 15.0 - 2.0 * 1.4);
  EXPECT_LT(e.phi_deg, 16.0 + 2.0 * 1.4);
  EXPECT_LT(std::fabs(e.c), 2.0 * 3.5e3);
  // σ3 within 1 % at every record after the first 0.5 % of axial strain, and quasi-static.
  for (const auto* s : {&low_series, &high_series}) {
    for (const auto& row : *s) {
      if (row.axial_strain >= kSettleStrain) {
        EXPECT_LT(std::fabs(row.sigma3_error), 0.01) << row.axial_strain;
      }
    }
  }
  EXPECT_TRUE(low.quasi_static);
  EXPECT_TRUE(high.quasi_static);
  EXPECT_GT(low.inertial_number_median, 0.0);
  EXPECT_LT(low.inertial_number_median, 1e-3);
}

// A bonded sample at low confinement fails along a band, and the block above it slides sideways.
// Between frictionless platens only the two lateral servos hold the sample; when the damping
// reference followed their common drift, that slide fed itself and σ3 strayed by several percent
// for a whole record (5.46 % here, 0.08 % now).
TEST(DemQuasiStatic, ServoHoldsSigma3WhileABondedSampleSlidesOnItsBand) {
  // The 800-disc sample, 160 mm wide (the paper sample's proportions). At 400 discs a
  // column collapsing next to a wall can pull away from it faster than the servo's speed cap, and
  // σ3 then misses by up to 0.9 % for one record: a physical event of so small a sample.
  static const Sample sample = [] {
    Config c = default_config();
    c.n_discs = 800;
    c.width = 0.16;
    c.seed = 5;  // seeds 1-5 of this sample missed σ3 by 0.19, 0.83, 0.21, 1.12, 5.46 % before
    c.threads = 1;
    return prepare_sample(c);
  }();
  std::vector<SeriesRow> series;
  const auto s = run_test(50e3, 2000.0, 0.15, 1e-4, &series, &sample);
  double worst = 0.0;
  for (const auto& row : series) {
    if (row.axial_strain >= kSettleStrain) worst = std::max(worst, std::fabs(row.sigma3_error));
  }
  std::printf("R_tb 2 kN, sigma3 50 kPa, 800 discs to 15 %%: max sigma3 error %.3f %%\n", 100.0 * worst);
  EXPECT_LT(worst, 0.01);
  EXPECT_TRUE(s.peak_is_distinct);
}

// With contact damping the wall dashpots add a force that grows with the wall's own speed; a
// servo gain that ignored them made the walls oscillate at their speed cap for β above about 0.15,
// and consolidation never reached σ3 (49 % off after a million steps at β = 0.3 on the paper
// sample; here, at β = 0.5, "did not reach equilibrium within equilibrium.max_steps").
TEST(DemQuasiStatic, ServoSettlesWithStrongContactDamping) {
  std::vector<SeriesRow> series;
  BiaxialSummary s;
  ASSERT_NO_THROW(s = run_test(100e3, 0.0, 0.01, 1e-4, &series, nullptr, 0.5));
  ASSERT_FALSE(series.empty());
  double worst = 0.0;
  for (const auto& row : series) {
    if (row.axial_strain >= kSettleStrain) worst = std::max(worst, std::fabs(row.sigma3_error));
  }
  std::printf("contact damping 0.5, sigma3 100 kPa, 400 discs to 1 %%: max sigma3 error %.3f %%\n",
              100.0 * worst);
  EXPECT_LT(worst, 0.01);
}

TEST(DemQuasiStatic, HalvingTheRateLeavesTheBondedPeak) {
  const auto base = run_test(100e3, 2000.0, 0.02, 1e-4);
  const auto slow = run_test(100e3, 2000.0, 0.02, 0.5e-4);
  std::printf("R_tb 2 kN, sigma3 100 kPa, 400 discs: peak %.2f kPa at I 1e-4, %.2f kPa at I 5e-5\n",
              base.peak_q / 1e3, slow.peak_q / 1e3);
  EXPECT_TRUE(base.peak_is_distinct);  // a bonded sample softens after its peak
  EXPECT_TRUE(slow.peak_is_distinct);
  // At full size halving the rate from 1e-4 moved the bonded peak by -4.1 % (50 kPa) and -4.3 %
  // (200 kPa), from the default 5e-5 by -0.4 % and -1.3 % (docs/dem.md); 400 discs fail through a
  // handful of bond chains, whose timing moves the peak by a few percent more. With damping of
  // the absolute velocity, halving the rate cut q by 38 %.
  EXPECT_NEAR(slow.peak_q, base.peak_q, 0.08 * base.peak_q);
}

TEST(DemSummary, FiguresOfASyntheticCurve) {
  // q rises to 100 kPa at 1 %, softens to 60 kPa; ε_v dips to −0.2 %, dilates to +1 % at 5 % strain
  // and contracts to −0.5 % at the end: the dilation shown is the rise of 1.2 %.
  BiaxialResult result;
  result.info.bonds_formed = 10;
  for (int k = 0; k <= 200; ++k) {
    SeriesRow row;
    row.axial_strain = 0.0005 * k;
    const double e = row.axial_strain;
    row.q = e <= 0.01 ? 1e7 * e : std::max(60e3, 100e3 - 1e6 * (e - 0.01));
    row.volumetric_strain =
        e <= 0.005 ? -0.4 * e : (e <= 0.05 ? -0.002 + 0.012 * (e - 0.005) / 0.045 : 0.01 - 0.3 * (e - 0.05));
    row.sigma3 = 100e3;
    row.p = row.sigma3 + row.q;
    row.sigma1 = row.p + row.q;
    row.bonds_broken_tension = k / 40;
    row.bonds_intact = 10 - k / 40;
    result.series.push_back(row);
  }
  const auto s = summarize(result, 1e-3, 0.02);
  EXPECT_TRUE(s.peak_is_distinct);
  EXPECT_NEAR(s.axial_strain_at_peak, 0.01, 0.5 * kPeakWindow);  // the smoothed peak leans to the slow side
  EXPECT_NEAR(s.raw_peak_q, 100e3, 1e-6);
  EXPECT_LT(s.peak_q, 100e3);  // smoothed over 0.25 %: below the sharp tip
  EXPECT_GT(s.peak_q, 95e3);
  EXPECT_NEAR(s.residual_q, 60e3, 1e-6);
  EXPECT_NEAR(s.min_volumetric_strain, -0.005, 1e-9);  // the end
  EXPECT_NEAR(s.max_dilation, 0.012, 1e-9);
  EXPECT_NEAR(s.bonds_broken_fraction, 0.5, 1e-12);
}

}  // namespace
}  // namespace bondlab::dem
