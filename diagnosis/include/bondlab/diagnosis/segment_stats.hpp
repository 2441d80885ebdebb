#pragma once
// "Where" the law fails: model errors split by segment — test type × normal force × branch of the
// curve — with the numbers that separate a systematic misfit from noise and specimen scatter:
//   * rmse and bias in newtons and in units of the measurement noise σ (estimated from the data);
//   * a runs test on the residual signs (noise changes sign often, a misfit rarely: z << 0);
//   * consistency across specimens: the residual's shape (mean, trend, curvature over the branch,
//     Legendre coefficients in σ units) must agree between the tests of the same type, branch and
//     sign of the normal force. Specimen scatter misfits each specimen in its own direction; a
//     missing effect misfits them all in the same one.

#include <string>
#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/features.hpp"

namespace bondlab::diagnosis {

struct SegmentStats {
  contactlaw::TestType test_type = contactlaw::TestType::shear;
  bool moment = false;        // the moment of a rotation test (its values in N*m, not N)
  double normal_force = 0.0;  // [N] (replicates at the same normal force share a segment)
  contactlaw::CurveBranch branch = contactlaw::CurveBranch::pre_peak;  // envelope_peak: the strength envelope
  std::size_t n = 0;                                                   // samples
  std::size_t tests = 0;                                               // tests contributing
  double rmse = 0.0;                                                   // [N]
  double bias = 0.0;                      // mean of measured − model [N]; > 0: the model is below the data
  double noise = 0.0;                     // rms measurement noise of these samples [N]
  double mean_square = 0.0;               // mean of (residual/σ)²: 1 for a perfect model
  double runs_z = 0.0;                    // Wald–Wolfowitz z of the residual signs (≤ -3: systematic)
  double consistency_t = 0.0;             // largest |t| of the shape coefficients across specimens
  bool consistent = false;                // the specimens agree on the misfit's shape
  bool systematic = false;                // flagged: beyond noise, structured and consistent
  std::vector<std::size_t> test_indices;  // into the dataset
  [[nodiscard]] double rmse_in_noise() const { return noise > 0.0 ? rmse / noise : 0.0; }
  [[nodiscard]] double excess() const { return static_cast<double>(n) * std::max(mean_square - 1.0, 0.0); }
};

struct SegmentThresholds {
  double min_rmse_in_noise = 3.0;  // rmse ≥ 3σ: specimen scatter alone reaches 2σ in short branches
  double max_runs_z = -3.0;
  double min_consistency_t = 5.0;
  // Envelope segments: rms of the peaks' misfit ≥ 3 replicate standard deviations. The scatter
  // comes from a handful of replicate pairs and is itself uncertain; it is therefore taken as the
  // larger of its robust and its rms estimate (calibration::replicate_scatter).
  double min_envelope_z = 3.0;
  // ... and never below 2 % of the strength: from the ~7 replicate pairs of a rod campaign the
  // scatter estimate can come out half the true one (a noise-only dataset with 1 % scatter then
  // showed a 4.3-unit "misfit"), and a strength misfit under 2 % is below what rod tests resolve.
  double min_envelope_scatter = 0.02;
  // ... and the replicates agree on the side: |bias| ≥ 0.8 rmse.
  double min_envelope_agreement = 0.8;
};

// The strength envelope as segments of its own, branch envelope_peak: per normal force of the
// shear tests, each test's measured peak against the model's strength for it — one number per test,
// not the few samples of a curve around the drop — in units of the replicate scatter of strengths
// (`peak_scatter` × the model's strength, combined with the peak's own standard error). n is the
// number of tests, so that excess() weighs an envelope segment by the tests it carries.
// model_peaks[t]: the model's strength for test t (NaN where it has none).
[[nodiscard]] std::vector<SegmentStats> envelope_statistics(
    const calibration::Dataset& dataset, const std::vector<calibration::AnalysedTest>& analysed,
    const std::vector<double>& model_peaks, double peak_scatter, const SegmentThresholds& thresholds = {});

// residuals[t][i]: measured − model of sample i of test t; sigma[t]: that test's noise [N].
[[nodiscard]] std::vector<SegmentStats> segment_statistics(
    const calibration::Dataset& dataset, const std::vector<calibration::AnalysedTest>& analysed,
    const std::vector<std::vector<double>>& residuals, const std::vector<double>& sigma,
    const SegmentThresholds& thresholds = {});

// A plain sentence for a flagged segment ("shear, post-peak, F_n = 4 kN: the model drops to the
// residual too early (measured above the model by 412 N, 9.3 σ)").
[[nodiscard]] std::string describe(const SegmentStats& segment);
[[nodiscard]] std::string segment_label(const SegmentStats& segment);  // "shear/post_peak/F_n=4kN"

// The envelope's pattern across normal forces, from its segments: "the peak shear strength falls
// below the law above F_n = 4 kN" (empty when no envelope segment is flagged).
[[nodiscard]] std::vector<std::string> describe_envelope_pattern(const std::vector<SegmentStats>& segments);

// Patterns across the segments of one branch ("the pre_peak error grows with F_n", "every F_n > 0").
[[nodiscard]] std::vector<std::string> describe_patterns(const std::vector<SegmentStats>& segments);

}  // namespace bondlab::diagnosis
