#pragma once
// Long curves (lab loggers at high rates) thinned to the resolution that model comparison needs.
//
// The diagnosis compares models through statistics that count samples — information criteria, runs
// tests, effective sample sizes. Whatever the logging rate, the evidence about the law is limited by
// the specimens (their scatter leaves smooth, correlated residuals), not by the samples: a curve
// logged 30 times as densely would otherwise make every criterion 30 times more confident, and a
// misfit within specimen scatter would pass for a missing effect. Thinning each test to every k-th
// sample keeps each retained sample an honest single measurement (its noise is the noise of one
// sample, which averaging would hide) and makes a densely logged dataset read like the same tests
// logged at an ordinary rate. The samples that carry the test's strength — the last one before a
// brittle drop and the first after it — are always kept, so the measured strengths are not thinned.

#include <cstddef>
#include <vector>

#include "bondlab/calibration/dataset.hpp"

namespace bondlab::calibration {

// Tests are thinned only when they have at least twice this many samples; a thinned test keeps
// about this many (n / ⌊n / kComparisonSamplesPerTest⌋).
inline constexpr std::size_t kComparisonSamplesPerTest = 500;

struct DecimatedDataset {
  Dataset data;
  // Per test: the stride k (1: not thinned) and the indices of the retained samples in the original.
  std::vector<std::size_t> stride;
  std::vector<std::vector<std::size_t>> kept;
  [[nodiscard]] bool thinned() const noexcept;
};

// Every k-th sample of each test with k = ⌊n / samples_per_test⌋ (k = 1 below twice that), plus the
// last sample and the two samples around the measured failure (segments.hpp, peak_index).
[[nodiscard]] DecimatedDataset decimate(const Dataset& dataset,
                                        std::size_t samples_per_test = kComparisonSamplesPerTest);

}  // namespace bondlab::calibration
