#pragma once
// Stage 1 of the calibration, per test: what the curve says by itself — stiffness from the elastic
// branch (robust straight-line fit with Ceres), the peak force, the residual level — plus the noise
// and the branches they were read from. Later stages combine these across tests.

#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/segments.hpp"

namespace bondlab::calibration {

struct TestFeatures {
  double noise = 0.0;             // estimate_noise [N]
  double sigma = 0.0;             // weighting_noise: the noise used to weight residuals [N]
  double stiffness = 0.0;         // slope of the elastic branch [N/m] (0 if it has < 2 samples)
  double stiffness_stderr = 0.0;  // [N/m]
  double intercept = 0.0;         // force at zero displacement of that line [N]
  bool has_peak = false;          // tension/shear: a drop; compression: crushing
  // The strength read from the curve [N]: for a brittle drop, the local straight line through the
  // last samples before the drop evaluated at the last one (as precise as several samples, and free
  // of the upward bias of "the largest noisy sample"); otherwise the force at the peak sample.
  double peak_force = 0.0;
  double peak_stderr = 0.0;        // its standard error [N]
  double peak_displacement = 0.0;  // [m]
  bool has_residual = false;
  double residual_force = 0.0;   // median of the residual plateau [N]
  double residual_stderr = 0.0;  // [N]
};

struct AnalysedTest {
  CurveSegments segments;
  TestFeatures features;
};

// Segments + features of one test.
[[nodiscard]] AnalysedTest analyse_test(const MeasuredTest& test);
// ... of every test, in the dataset's order.
[[nodiscard]] std::vector<AnalysedTest> analyse_dataset(const Dataset& dataset);

// Robust straight-line fit F = a + k·u over samples [range) with a Huber loss of scale 2σ (Ceres).
struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;
  double slope_stderr = 0.0;
};
[[nodiscard]] LineFit fit_line(const contactlaw::RodCurve& curve, IndexRange range, double sigma);

}  // namespace bondlab::calibration
