// Segment statistics on hand-made residuals: noise is not flagged, a consistent misfit is,
// and a misfit whose sign differs between specimens (scatter) is not.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bondlab/calibration/features.hpp"
#include "bondlab/diagnosis/segment_stats.hpp"

namespace bondlab::diagnosis {
namespace {

namespace cl = bondlab::contactlaw;
namespace cal = bondlab::calibration;

struct Fixture {
  cal::Dataset data;
  std::vector<cal::AnalysedTest> analysed;
};

// Four shear tests at 4 kN: linear up to a peak, then a plateau.
Fixture shear_tests() {
  Fixture f;
  for (int t = 0; t < 4; ++t) {
    cal::MeasuredTest test;
    test.curve = {"S" + std::to_string(t), cl::TestType::shear, 4000.0, {}, {}};
    for (int i = 0; i <= 200; ++i) {
      const double u = i * 1e-6;
      test.curve.displacement.push_back(u);
      test.curve.force.push_back(u <= 70e-6 ? 6e7 * u : 800.0);
    }
    test.lines.assign(test.curve.force.size(), 0);
    f.data.tests.push_back(test);
  }
  f.analysed = cal::analyse_dataset(f.data);
  return f;
}

std::vector<std::vector<double>> noise(const Fixture& f, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<std::vector<double>> r;
  for (const auto& t : f.data.tests) {
    r.emplace_back();
    for (std::size_t i = 0; i < t.size(); ++i) r.back().push_back(n(rng));
  }
  return r;
}

const SegmentStats* find(const std::vector<SegmentStats>& s, const std::string& branch) {
  for (const auto& x : s) {
    if (bondlab::contactlaw::to_string(x.branch) == branch) return &x;
  }
  return nullptr;
}

TEST(Segments, NoiseIsNotFlagged) {
  const auto f = shear_tests();
  const auto stats = segment_statistics(f.data, f.analysed, noise(f, 10.0, 1), std::vector<double>(4, 10.0));
  ASSERT_FALSE(stats.empty());
  std::size_t samples = 0;
  for (const auto& s : stats) {
    SCOPED_TRACE(describe(s));
    EXPECT_FALSE(s.systematic);
    EXPECT_EQ(s.tests, 4u);
    EXPECT_DOUBLE_EQ(s.noise, 10.0);
    // rmse/σ of n samples of pure noise is √(χ²_n/n): 1 with a standard deviation of 1/√(2n) (0.03
    // for 500 samples). Within four of them.
    EXPECT_NEAR(s.rmse_in_noise(), 1.0, 4.0 / std::sqrt(2.0 * static_cast<double>(s.n)));
    EXPECT_NEAR(s.mean_square, s.rmse_in_noise() * s.rmse_in_noise(), 1e-12);
    // The bias of n samples of noise: σ/√n, within four of them.
    EXPECT_NEAR(s.bias, 0.0, 4.0 * 10.0 / std::sqrt(static_cast<double>(s.n)));
    samples += s.n;
  }
  EXPECT_EQ(samples, 4u * 201u);  // every sample in one segment
}

TEST(Segments, AConsistentMisfitIsFlaggedAndDescribed) {
  const auto f = shear_tests();
  auto r = noise(f, 10.0, 2);
  for (std::size_t t = 0; t < r.size(); ++t) {
    for (std::size_t i = 0; i < r[t].size(); ++i) {
      if (f.analysed[t].segments.branch_at(i) == bondlab::contactlaw::CurveBranch::residual) r[t][i] += 80.0;  // the model is 8σ low
    }
  }
  const auto stats = segment_statistics(f.data, f.analysed, r, std::vector<double>(4, 10.0));
  const auto* residual = find(stats, "residual");
  ASSERT_NE(residual, nullptr);
  EXPECT_TRUE(residual->systematic);
  EXPECT_GT(residual->bias, 70.0);
  EXPECT_NE(describe(*residual).find("residual plateau lies above"), std::string::npos)
      << describe(*residual);
  EXPECT_EQ(stats.front().branch, bondlab::contactlaw::CurveBranch::residual);  // worst first
}

TEST(Segments, ScatterBetweenSpecimensIsNotFlagged) {
  const auto f = shear_tests();
  auto r = noise(f, 10.0, 3);
  const double offsets[] = {80.0, -70.0, 60.0, -90.0};  // each specimen off in its own direction
  for (std::size_t t = 0; t < r.size(); ++t) {
    for (std::size_t i = 0; i < r[t].size(); ++i) {
      if (f.analysed[t].segments.branch_at(i) == bondlab::contactlaw::CurveBranch::residual) r[t][i] += offsets[t];
    }
  }
  const auto stats = segment_statistics(f.data, f.analysed, r, std::vector<double>(4, 10.0));
  const auto* residual = find(stats, "residual");
  ASSERT_NE(residual, nullptr);
  EXPECT_GT(residual->rmse_in_noise(), 3.0);  // far beyond noise ...
  EXPECT_FALSE(residual->consistent);         // ... but the specimens disagree
  EXPECT_FALSE(residual->systematic);
}

}  // namespace
}  // namespace bondlab::diagnosis
