// Densely logged curves (lab loggers at high rates): the branches are found as on an ordinary
// curve, and decimate() thins a long test to the comparison's resolution, keeping its failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>

#include "bondlab/calibration/decimate.hpp"
#include "bondlab/calibration/features.hpp"
#include "bondlab/calibration/synthetic.hpp"

namespace bondlab::calibration {
namespace {

namespace cl = bondlab::contactlaw;

Dataset base_law_data(int samples_per_test) {
  SyntheticOptions options;
  options.samples_per_test = samples_per_test;
  options.seed = 3;
  return make_base_dataset(options);
}

// The index of the largest fall from one sample to the next: on these curves, the failure.
std::size_t largest_fall(const std::vector<double>& f) {
  std::size_t at = 0;
  for (std::size_t i = 0; i + 1 < f.size(); ++i) {
    if (f[i] - f[i + 1] > f[at] - f[at + 1]) at = i;
  }
  return at;
}

TEST(DenseLogging, TheBrittleDropIsFoundAsOnAnOrdinaryCurve) {
  // Near the peak the force rises by under a newton per sample here, far less than the noise, so
  // the smoothed maximum lies many samples before the drop.
  const auto dense = base_law_data(14000);
  const auto ordinary = base_law_data(500);
  ASSERT_EQ(dense.tests.size(), ordinary.tests.size());
  for (std::size_t t = 0; t < dense.tests.size(); ++t) {
    const auto& test = dense.tests[t];
    SCOPED_TRACE(test.id());
    const auto a = analyse_test(test);
    const auto b = analyse_test(ordinary.tests[t]);
    EXPECT_EQ(a.segments.has_peak, b.segments.has_peak);
    EXPECT_EQ(a.segments.brittle, b.segments.brittle);
    if (test.type() == cl::TestType::compression) continue;
    ASSERT_TRUE(a.segments.brittle);
    EXPECT_EQ(a.segments.peak_index, largest_fall(test.curve.force));
    // The strength is read at the drop: within the noise of the sample before it.
    EXPECT_NEAR(a.features.peak_force, test.curve.force[a.segments.peak_index], 4.0 * a.features.noise);
  }
}

TEST(DenseLogging, DecimateThinsLongTestsAndKeepsTheirFailure) {
  const auto dense = base_law_data(1600);
  const auto thinned = decimate(dense);
  ASSERT_EQ(thinned.data.tests.size(), dense.tests.size());
  EXPECT_TRUE(thinned.thinned());
  for (std::size_t t = 0; t < dense.tests.size(); ++t) {
    const auto& test = dense.tests[t];
    SCOPED_TRACE(test.id());
    const auto& kept = thinned.kept[t];
    EXPECT_EQ(thinned.stride[t], test.size() / kComparisonSamplesPerTest);
    EXPECT_GE(kept.size(), kComparisonSamplesPerTest);
    EXPECT_LE(kept.size(), test.size() / thinned.stride[t] + 4);
    EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
    EXPECT_EQ(kept.front(), 0u);
    EXPECT_EQ(kept.back(), test.size() - 1);
    const auto& out = thinned.data.tests[t];
    ASSERT_EQ(out.size(), kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) {
      ASSERT_EQ(out.curve.force[k], test.curve.force[kept[k]]);
      ASSERT_EQ(out.curve.displacement[k], test.curve.displacement[kept[k]]);
    }
    const auto whole = analyse_test(test);
    if (!whole.segments.has_peak) continue;
    for (const std::size_t i : {whole.segments.peak_index, whole.segments.peak_index + 1}) {
      EXPECT_TRUE(std::binary_search(kept.begin(), kept.end(), i)) << "sample " << i;
    }
    // ... so the thinned curve fails where the whole one does, at the same force.
    const auto part = analyse_test(out);
    EXPECT_EQ(part.segments.brittle, whole.segments.brittle);
    EXPECT_EQ(kept[part.segments.peak_index], whole.segments.peak_index);
  }
}

TEST(DenseLogging, OrdinaryTestsAreLeftAlone) {
  const auto data = base_law_data(500);
  const auto thinned = decimate(data);
  EXPECT_FALSE(thinned.thinned());
  for (std::size_t t = 0; t < data.tests.size(); ++t) {
    EXPECT_EQ(thinned.stride[t], 1u);
    EXPECT_EQ(thinned.data.tests[t].curve.force, data.tests[t].curve.force);
  }
}

}  // namespace
}  // namespace bondlab::calibration
