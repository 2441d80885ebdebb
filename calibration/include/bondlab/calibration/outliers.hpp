#pragma once
// Tests that disagree with their replicates: a defective specimen (a flawed cement layer, a
// misaligned rod) among sound twins. Fitted with the others it pulls the law and leaves a misfit
// that looks like a missing effect; the diagnosis names it and leaves it out instead.
//
// The statistic, per feature (the peak or crushing force, and the elastic stiffness, as stage 1 reads
// them from each curve by itself):
//   * the replicate scatter s: relative deviations of every test from its condition's mean (same type
//     and normal force), each scaled to one specimen's spread by sqrt(n_c/(n_c − 1)), pooled over
//     every condition with replicates, robustly: s = 1.4826 · median |d|. A median ignores the few
//     deviations a defective specimen makes (both members of its pair among ~7 pairs);
//   * with three or more replicates, a test is an outlier when it lies more than kOutlierZ · s (and
//     kOutlierShare) from the median of its replicates — the median of the others is not moved by it;
//   * with two, the pair's difference tells that one of them is off but not which: the one that is
//     off is the one farther from what the other conditions say (the stiffness of the same type at
//     other normal forces; the peak interpolated from the neighbouring normal forces' medians), and
//     it must itself lie more than kReferenceZ · s from that reference. A systematic departure of
//     the law (a whole condition off) moves both replicates together and is not an outlier.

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
// With two replicates, the odd one out must also lie 3 s from the other conditions' reference.
inline constexpr double kReferenceZ = 3.0;

struct OutlierTest {
  std::size_t index = 0;  // into the dataset
  std::string test_id;
  std::string feature;      // "peak" or "stiffness"
  double value = 0.0;       // the test's own [N or N/m]
  double replicates = 0.0;  // median of its replicates' values
  double reference = 0.0;   // what the other conditions say (0: not used)
  double deviation = 0.0;   // (value − replicates) / replicates
  double robust_z = 0.0;    // deviation in units of the pooled replicate scatter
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

// At most one entry per test (the feature with the larger z), in dataset order.
[[nodiscard]] std::vector<OutlierTest> find_outliers(const Dataset& dataset,
                                                     const std::vector<AnalysedTest>& analysed);

// The dataset without the tests at `indices`.
[[nodiscard]] Dataset without_tests(const Dataset& dataset, const std::vector<std::size_t>& indices);

}  // namespace bondlab::calibration
