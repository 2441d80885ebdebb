// The fitter with the example effect that keeps a history (examples/effects/cyclic_degradation.cpp,
// compiled into this test as a user's effect would be): curves the rod driver makes with it are
// fitted with it, and its parameter comes back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/effect_search.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/contactlaw/rod_csv.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {
namespace {

namespace cl = bondlab::contactlaw;

TEST(ExampleHistoryEffect, TheFitterRecoversItsParameter) {
  const cl::Effect* effect = cl::EffectRegistry::instance().find("cyclic_degradation");
  ASSERT_NE(effect, nullptr) << "examples/effects/cyclic_degradation.cpp is compiled into this test";
  constexpr double kTruth = 3.0e3;  // 1/m: the peak falls by exp(-u_peak/l_d), 16-22 % at these peaks
  const cl::ExtendedLaw law(cl::paper_rod(), {cl::ActiveEffect{effect, {kTruth}}});
  // The paper's suite, two specimens per test, with 10 N of measurement noise.
  std::vector<cl::RodCurve> curves;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 10.0);
  for (const auto& spec : cl::paper_suite(cl::paper_rod(), 300)) {
    for (const char* specimen : {"a", "b"}) {
      auto curve = cl::run_rod_test(law, spec).curve;
      curve.test_id += specimen;
      for (auto& f : curve.force) f += noise(rng);
      curves.push_back(curve);
    }
  }
  const auto file =
      std::filesystem::temp_directory_path() / ("bondlab_cyclic_" + std::to_string(::getpid()) + ".csv");
  cl::write_rod_csv(file, curves);
  const auto dataset = load_rod_csv(file);
  std::filesystem::remove(file);
  // On monotonic curves the degradation is a factor exp(-R_sb/(k_s l_d)) on every peak, which a
  // refitted envelope (R_s0, m, n) absorbs; with the envelope held at the generator's values the
  // peaks identify l_d.
  CalibrationOptions options;
  options.fix = {
      {"R_s0", bondlab::paper::eq1_R_s0}, {"m", bondlab::paper::eq1_m}, {"n", bondlab::paper::eq1_n}};
  const auto base = calibrate(dataset, options);
  const auto fitted = fit_with_effects(dataset, base, {effect});
  ASSERT_EQ(fitted.effects.size(), 1u);
  EXPECT_NEAR(fitted.effects[0].values[0], kTruth, 0.05 * kTruth);
  EXPECT_LT(fitted.fit.rmse, base.joint.rmse) << "the effect explains what the base law cannot";
}

}  // namespace
}  // namespace bondlab::calibration
