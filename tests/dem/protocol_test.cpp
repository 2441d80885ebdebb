// Grading, configuration, preparation and the biaxial protocol on small samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/preparation.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/validate.hpp"
#include "bondlab/dem/walls.hpp"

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
  // Each refused override names its key and what was expected, and leaves the configuration as it was.
  const struct {
    const char* assignment;
    const char* key;
    const char* expected;
  } refused[] = {{"sample.colour=red", "sample.colour", "unknown configuration key"},
                 {"sample.n_discs=12.5", "sample.n_discs", "expected a non-negative integer"},
                 {"sample.n_discs=-3", "sample.n_discs", "expected a non-negative integer"},
                 {"sample.d50=7kPa", "sample.d50", "length"},
                 {"biaxial.sigma3=fast", "biaxial.sigma3", "fast"},
                 {"sample.n_discs", "sample.n_discs", "expected section.key=value"}};
  for (const auto& r : refused) {
    const Config before = c;
    try {
      apply_override(c, r.assignment);
      ADD_FAILURE() << r.assignment << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(r.key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(r.expected), std::string::npos) << e.what();
    }
    EXPECT_EQ(to_toml(c), to_toml(before)) << r.assignment;
  }
  try {
    (void)parse_config("[sample]\nd50 = true\n", "cfg.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.toml:2"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sample.d50"), std::string::npos);
  }
  // The round trip of every key, each set to a value other than its default: files_test.cpp.
}

// The servo's law (walls.hpp) from what it promises: a wall whose stress is off by Δσ moves so that
// its contact springs (summed stiffness k·contacts) and dashpots (Walls::damping) take up the
// fraction α of Δσ·A in one step, outward when the stress is too high; never faster than v_max; a
// wall touching nothing moves as if one contact held it; the integral part adds κ·G·Δσ per step.
TEST(DemServo, TakesUpItsShareOfTheStressErrorPerStepWithinItsSpeedCap) {
  constexpr double k_wall = 1.5e8, dt = 1e-6, thickness = 1.0, target = 100e3;
  Walls walls;
  walls.pos = {0.0, 0.4, 0.0, 0.7};
  walls.contacts = {5, 7, 3, 0};
  walls.damping = {0.0, 40.0, 0.0, 0.0};
  const double length[4] = {0.7, 0.7, 0.4, 0.4};  // the left and right walls are as long as the box is high
  const StressServo servo{0.5, 0.05, 0.0};
  for (const double ratio : {1.0 + 2e-5, 1.0 - 3e-5}) {  // stress above and below the target
    for (int w = 0; w < 4; ++w) {
      SCOPED_TRACE("wall " + std::to_string(w) + ", stress/target " + std::to_string(ratio));
      const double area = length[w] * thickness;
      walls.force[w] = ratio * target * area;
      const double error = ratio * target - target;
      const double v = servo.velocity(walls, w, target, thickness, k_wall, dt);
      ASSERT_LT(std::fabs(v), servo.v_max);  // below the cap
      // Too high a stress opens the box (outward), too low closes it.
      EXPECT_GT(v * outward(w) * error, 0.0);
      // The force the wall sheds in one step at that speed: springs k·n·|v|·dt plus dashpots c·|v|.
      const double springs = k_wall * std::max(walls.contacts[w], 1);
      const double shed = (springs * dt + walls.damping[w]) * std::fabs(v);
      EXPECT_NEAR(shed, servo.alpha * std::fabs(error) * area, 1e-9 * std::fabs(error) * area);
      EXPECT_EQ(walls.servo_integral[w], 0.0);  // κ = 0: no stored part
    }
  }
  // A large error is corrected at the speed cap, not beyond.
  walls.force[kLeft] = 3.0 * target * 0.7;
  EXPECT_DOUBLE_EQ(servo.velocity(walls, kLeft, target, thickness, k_wall, dt), -servo.v_max);
  walls.force[kTop] = 0.0;  // nothing presses on the top wall: it approaches at the cap
  EXPECT_DOUBLE_EQ(servo.velocity(walls, kTop, target, thickness, k_wall, dt), -servo.v_max);
  // The integral part: after N steps at a constant error the speed is G·Δσ·(1 + Nκ), and the
  // stored part stops at the cap.
  const StressServo pi{0.5, 0.05, 0.01};
  walls.force[kRight] = (1.0 + 1e-5) * target * 0.7;
  walls.servo_integral[kRight] = 0.0;
  const double gain = pi.alpha * 0.7 / (k_wall * 7 * dt + 40.0);
  double v = 0.0;
  for (int step = 1; step <= 50; ++step) v = pi.velocity(walls, kRight, target, thickness, k_wall, dt);
  EXPECT_NEAR(v, gain * 1e-5 * target * (1.0 + 50 * pi.integral), 1e-9 * gain * 1e-5 * target);
  for (int step = 0; step < 200000 && walls.servo_integral[kRight] < pi.v_max; ++step) {
    (void)pi.velocity(walls, kRight, target, thickness, k_wall, dt);
  }
  EXPECT_DOUBLE_EQ(walls.servo_integral[kRight], pi.v_max);
  EXPECT_DOUBLE_EQ(pi.velocity(walls, kRight, target, thickness, k_wall, dt), pi.v_max);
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

// Rotation held in the 1D compression (preparation.fixed_rotation = 1): the sample keeps more of the
// under-compacted void ratio than with free discs at the same friction, reaches the target with
// the friction calibration, and leaves preparation with every disc's own inertia, at rest.
TEST(DemPreparation, RotationHeldInThe1DCompressionKeepsTheVoidRatio) {
  auto c = small_config();
  c.n_discs = 400;
  c.void_ratio_tolerance = 0.0;  // the friction of contact.mu for both
  const auto free_discs = prepare_sample(c);
  c.fixed_rotation = 1;
  const auto held = prepare_sample(c);
  EXPECT_EQ(free_discs.report.void_ratio_ucm, held.report.void_ratio_ucm);  // the same under-compaction
  EXPECT_GT(held.report.void_ratio, free_discs.report.void_ratio + 0.002)
      << "free " << free_discs.report.void_ratio << ", held " << held.report.void_ratio;
  c.void_ratio_tolerance = 0.002;
  const auto calibrated = prepare_sample(c);
  EXPECT_NEAR(calibrated.report.void_ratio, c.void_ratio, 0.002)
      << "1D friction " << calibrated.report.friction_1d;
  EXPECT_NEAR(calibrated.report.sigma_y, c.pressure, c.stress_tolerance * c.pressure);
  const auto& p = calibrated.state.particles;
  for (std::size_t a = 0; a < p.size(); ++a) {
    const double mass = c.density * std::numbers::pi * p.r[a] * p.r[a] * c.thickness;
    ASSERT_EQ(p.inv_inertia[a], 2.0 / (mass * p.r[a] * p.r[a])) << a;
    ASSERT_EQ(p.omega[a], 0.0) << a;
  }
  c.fixed_rotation = 3;
  EXPECT_THROW(validate_config(c), InputError);  // 0, 1 or 2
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
  const auto& series = result.series;
  ASSERT_GT(series.size(), 10u);
  EXPECT_GT(result.info.bonds_formed, 200);
  // Consolidated to σ3 on every wall before shearing (within equilibrium.stress_tolerance).
  EXPECT_NEAR(series.front().sigma3, c.sigma3, c.stress_tolerance * c.sigma3);
  EXPECT_NEAR(series.front().sigma1, c.sigma3, c.stress_tolerance * c.sigma3);
  // The servo holds σ3 within that tolerance at every record once the walls have taken up the rate.
  double worst = 0.0;
  for (const auto& row : series) {
    if (row.axial_strain >= kSettleStrain) worst = std::max(worst, std::fabs(row.sigma3_error));
  }
  EXPECT_LT(worst, c.stress_tolerance);
  // The axial walls close at the constant rate set from the inertial number: ε_a = ε̇·(t − t_0).
  EXPECT_NEAR(result.info.inertial_number, c.inertial_number, 1e-12);
  EXPECT_NEAR(result.info.strain_rate, c.inertial_number / (c.d50 * std::sqrt(c.density / c.sigma3)),
              1e-12 * result.info.strain_rate);
  for (const auto& row : series) {
    const double elapsed = row.time - series.front().time;
    EXPECT_NEAR(row.axial_strain, result.info.strain_rate * elapsed, 1e-9 + 1e-9 * row.axial_strain)
        << row.step;
  }
  EXPECT_NEAR(series.back().axial_strain, c.max_axial_strain,
              result.info.strain_rate * result.info.time_step + 1e-12);
  // Quasi-static: the measured inertial number and unbalanced-force ratio below their limits.
  const auto summary = summarize(result, c.max_inertial_number, c.max_unbalanced_force_ratio);
  EXPECT_TRUE(summary.quasi_static);
  EXPECT_LE(summary.inertial_number_median, c.max_inertial_number);
  // The bonded sample carries a deviator above what friction alone gives at the critical state:
  // q = σ3 sin φ*/(1 − sin φ*), sin φ* = 0.25 for 2D discs without rolling resistance (docs/dem.md).
  const double frictional = c.sigma3 * 0.25 / (1.0 - 0.25);
  std::printf(
      "R_tb 1 kN, sigma3 %.0f kPa, 300 discs to 3 %%: peak q %.2f kPa (friction alone %.2f kPa), max "
      "sigma3 error %.3f %%\n",
      c.sigma3 / 1e3, summary.peak_q / 1e3, frictional / 1e3, 100.0 * worst);
  EXPECT_GT(summary.peak_q, frictional);
  // A rate above the inertial-number limit is refused.
  run.config.strain_rate = 10.0 * c.max_inertial_number / (c.d50 * std::sqrt(c.density / c.sigma3));
  EXPECT_THROW((void)run_biaxial(sample, run), std::invalid_argument);
}

// While shearing, a lateral wall must move at least as fast as the sample widens (ε̇·W/2 at constant
// volume, more when it dilates): the protocol raises the servo's speed cap for the lateral walls.
// With the configured cap at a quarter of that speed, σ3 is still held.
TEST(DemBiaxial, LateralWallsOutrunTheServoCapWhileShearing) {
  auto c = small_config();
  const auto sample = prepare_sample(c);
  c.max_axial_strain = 0.015;
  c.checkpoint_every = 0;
  const double strain_rate = c.inertial_number / (c.d50 * std::sqrt(c.density / c.sigma3));
  c.servo_max_speed = 0.25 * strain_rate * sample.state.walls.width() / 2.0;
  BiaxialRun run;
  run.config = c;
  run.law = {"paper-dem", "", dem_parameters(c, 1000.0), {}, {}};
  run.law_origin = "test";
  const auto result = run_biaxial(sample, run);
  double worst = 0.0;
  for (const auto& row : result.series) {
    if (row.axial_strain >= kSettleStrain) worst = std::max(worst, std::fabs(row.sigma3_error));
  }
  EXPECT_LT(worst, c.stress_tolerance) << "cap " << c.servo_max_speed << " m/s";
}

}  // namespace
}  // namespace bondlab::dem
