#pragma once
// Tests that disagree with the others: a defective specimen (a flawed cement layer, a misaligned rod)
// among sound ones. Fitted with the others it pulls the law and leaves a misfit that looks like a
// missing effect; the diagnosis names it and leaves it out instead.
//
// Each test is judged by leave-one-out against what all the *other* tests predict for it, so that a
// defective specimen is found with one, two or more specimens per normal force. Per feature, as stage
// 1 reads them from each curve by itself (the peak or crushing force, the elastic stiffness):
//   * families: the shear peaks lie along an envelope — log R_sb against log(1 + F_n/R_tb), a straight
//     line for Eq. 1 with m = 1 and nearly one for any m — and are predicted by a robust line through
//     the others (Siegel's repeated median finds the points on it; least squares through those gives
//     the prediction and its leverage), twins at the same normal force included; the tension peaks,
//     the crushing forces and each type's stiffnesses form one level each, predicted by the median of
//     the others;
//   * the scatter s of the feature: 1.4826 × the median of every test's log deviation from its
//     prediction, each divided by sqrt(1 + the prediction's variance), pooled over the feature's
//     families — a median, so the defective specimen does not inflate it — and at least 2 % (5 % when
//     no two tests share a condition: a few deviations from a fitted envelope cannot rule out that an
//     honest batch scatters by that much);
//   * a test is an outlier when it lies kOutlierZ · s · sqrt(1 + its prediction's variance) and
//     kOutlierShare from its prediction, and — where it has replicates — kReferenceZ · s from their
//     median as well: a whole condition off moves every replicate together, and is the law's misfit,
//     not a defective specimen.
// Outliers are named one at a time, worst first, each search without those already named, at most one
// test in four.

#include <cstddef>
#include <string>
#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/features.hpp"

namespace bondlab::calibration {

// A test is an outlier beyond 5 replicate standard deviations: among the ~14-30 tests of a rod
// campaign, normal scatter exceeds that with probability < 1e-5 per test.
inline constexpr double kOutlierZ = 5.0;
// ... and only when it differs from its replicates by at least 10 %: a specimen within 10 % of its
// twins is ordinary lab scatter, whatever the pooled scatter of a very uniform batch says.
inline constexpr double kOutlierShare = 0.10;
// A test with replicates must also lie 3 s from their median.
inline constexpr double kReferenceZ = 3.0;

struct OutlierTest {
  std::size_t index = 0;  // into the dataset
  std::string test_id;
  std::string feature;      // "peak" or "stiffness"
  double value = 0.0;       // the test's own [N or N/m]
  double replicates = 0.0;  // median of its replicates' values (0: it has none)
  double reference = 0.0;   // what the other tests predict for it
  double deviation = 0.0;   // (value − reference) / reference
  double robust_z = 0.0;    // log deviation in units of s · sqrt(1 + the prediction's variance)
  double scatter = 0.0;     // that scatter s (relative)
  [[nodiscard]] std::string describe() const;
};

// Pooled relative replicate scatter of a feature ("peak", "stiffness") over the tests not in `skip`;
// 0 when no condition has two replicates with the feature. `robust`: the MAD-based s above; else the
// larger of it and the root mean square deviation (for data already cleared of outliers, where a
// scale that is too small would make ordinary scatter look systematic).
[[nodiscard]] double replicate_scatter(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                       const std::string& feature, bool robust = true,
                                       const std::vector<std::size_t>& skip = {});

// At most one entry per test, in dataset order.
[[nodiscard]] std::vector<OutlierTest> find_outliers(const Dataset& dataset,
                                                     const std::vector<AnalysedTest>& analysed);

// The dataset without the tests at `indices`.
[[nodiscard]] Dataset without_tests(const Dataset& dataset, const std::vector<std::size_t>& indices);

}  // namespace bondlab::calibration
