// Grading, configuration, preparation and the biaxial protocol on small samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/preparation.hpp"
#include "bondlab/dem/setup.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;

// A small sample: 300 discs in a 100 mm wide box, 3 layers; the paper's grading and void ratio.
Config small_config() {
  Config c = default_config();
  c.n_discs = 300;
  c.width = 0.1;
  c.layers = 3;
  c.threads = 1;
  c.void_ratio_tolerance = 0.0025;  // calibrate the 1D-compression friction (reachable at this size)
  return c;
}

TEST(DemGrading, PaperGradingHitsD50AndCu) {
  const auto c = default_config();
  const auto d = generate_diameters({c.size_classes, c.d_min, c.d_max, c.d50, c.C_u}, c.n_discs, 1);
  ASSERT_EQ(d.size(), 5000u);
  const auto s = grading_stats(d);
  EXPECT_EQ(s.classes, 10);
  EXPECT_DOUBLE_EQ(s.d_min, bondlab::paper::dem_d_min);
  EXPECT_DOUBLE_EQ(s.d_max, bondlab::paper::dem_d_max);
  EXPECT_NEAR(s.d50, bondlab::paper::dem_d50, 0.05e-3);
  EXPECT_NEAR(s.C_u, bondlab::paper::dem_C_u, 0.01);
}

TEST(DemConfig, OverridesAndErrorsNameTheKey) {
  Config c = default_config();
  apply_override(c, "sample.n_discs=800");
  apply_override(c, "biaxial.sigma3=50kPa");
  EXPECT_EQ(c.n_discs, 800);
  EXPECT_DOUBLE_EQ(c.sigma3, 50e3);
  try {
    apply_override(c, "sample.colour=red");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sample.colour"), std::string::npos);
  }
  EXPECT_THROW(apply_override(c, "sample.n_discs=12.5"), InputError);
  EXPECT_THROW(apply_override(c, "sample.d50=7kPa"), InputError);
  try {
    (void)parse_config("[sample]\nd50 = true\n", "cfg.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.toml:2"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sample.d50"), std::string::npos);
  }
  // Round trip: what a run records can be read back.
  EXPECT_EQ(to_toml(parse_config(to_toml(c), "x")), to_toml(c));
}

TEST(DemPreparation, ReachesTheTargetVoidRatioAndIsReproducible) {
  const auto c = small_config();
  const auto a = prepare_sample(c);
  EXPECT_NEAR(a.report.void_ratio_ucm, c.void_ratio, 1e-9);  // the top wall's position sets e
  EXPECT_NEAR(a.report.void_ratio, c.void_ratio, 0.005);     // after the 12.5 kPa 1D compression
  EXPECT_NEAR(a.report.sigma_y, c.pressure, c.stress_tolerance * c.pressure);
  EXPECT_LT(a.report.unbalanced_force_ratio, c.unbalanced_force_ratio);
  EXPECT_EQ(a.state.particles.size(), 300u);
  // Numbered in strips (about 12 discs across this box): contacts join nearby numbers, and the
  // numbers rise with height. The layers' random placement order spread them over a layer (100).
  std::int32_t spread = 0;
  for (const auto& contact : a.state.contacts) spread = std::max(spread, contact.j - contact.i);
  EXPECT_GT(spread, 0);
  EXPECT_LT(spread, 40);
  EXPECT_LT(a.state.particles.y[10], a.state.particles.y[290]);
  // Same seed: bit-identical sample; another seed: another sample.
  const auto b = prepare_sample(c);
  EXPECT_EQ(a.state.particles.x, b.state.particles.x);
  EXPECT_EQ(a.state.particles.y, b.state.particles.y);
  EXPECT_EQ(a.state.particles.omega, b.state.particles.omega);
  auto other = c;
  other.seed = 2;
  other.layers = 1;  // quicker; only has to differ
  EXPECT_NE(prepare_sample(other).state.particles.x, a.state.particles.x);
}

TEST(DemBiaxial, ServoHoldsSigma3AndTheRateIsQuasiStatic) {
  auto c = small_config();
  const auto sample = prepare_sample(c);
  c.max_axial_strain = 0.03;
  c.checkpoint_every = 0;
  BiaxialRun run;
  run.config = c;
  run.law = {"paper-dem", "", dem_parameters(c, 1000.0), {}, {}};
  run.law_origin = "test";
  const auto result = run_biaxial(sample, run);
  ASSERT_GT(result.series.size(), 10u);
  EXPECT_GT(result.info.bonds_formed, 200);
  // Consolidated to σ3 on every wall before shearing.
  EXPECT_NEAR(result.series.front().sigma3, c.sigma3, 0.01 * c.sigma3);
  EXPECT_NEAR(result.series.front().sigma1, c.sigma3, 0.01 * c.sigma3);
  double mean_error = 0.0;
  for (const auto& row : result.series) mean_error += std::fabs(row.sigma3_error);
  mean_error /= static_cast<double>(result.series.size());
  EXPECT_LT(mean_error, 0.01);  // servo-held σ3 within 1 % over the shearing
  EXPECT_NEAR(result.series.back().axial_strain, 0.03, 1e-3);
  EXPECT_GT(dem::peak_q(result.series).first, 10e3);  // the sample did carry a deviator
  EXPECT_NEAR(result.info.inertial_number, c.inertial_number, 1e-12);
  EXPECT_LE(result.series.back().inertial_number, c.max_inertial_number);
  // A rate above the inertial-number limit is refused.
  run.config.strain_rate = 10.0 * c.max_inertial_number / (c.d50 * std::sqrt(c.density / c.sigma3));
  EXPECT_THROW((void)run_biaxial(sample, run), std::invalid_argument);
}

}  // namespace
}  // namespace bondlab::dem
