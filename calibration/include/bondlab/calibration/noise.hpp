#pragma once
// Measurement noise estimated from the data itself, per test. The fit weights each test's samples
// by it, and the diagnosis expresses errors in units of it ("the model is 3σ off").

#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {

// Standard deviation [N] of the force noise of one curve. Each sample is compared with the straight
// line through its two neighbours (the local smooth); for piecewise-linear curves that line is exact
// except at the few kinks and drops, which the median ignores. σ = 1.4826·median|r_i| / sqrt(1 + w² +
// (1-w)²), where w is the interpolation weight (the factor makes r_i's variance σ² for any spacing).
// Returns 0 for a noise-free curve and for curves with fewer than 3 samples.
[[nodiscard]] double estimate_noise(const contactlaw::RodCurve& curve);

// The same for every test of a dataset, in the dataset's order.
[[nodiscard]] std::vector<double> estimate_noise(const Dataset& dataset);

// The noise level used to weight a test: the estimate, floored at a tiny fraction of the curve's
// force scale so that noise-free (synthetic) curves still give finite weights.
[[nodiscard]] double weighting_noise(const contactlaw::RodCurve& curve, double estimate);

}  // namespace bondlab::calibration
