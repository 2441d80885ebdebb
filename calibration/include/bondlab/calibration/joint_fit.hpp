#pragma once
// Stage 3 of the calibration: all free parameters of a LawModel refined together against every
// sample of every curve (Ceres, Levenberg–Marquardt, bounds), with the model's strengths matched to
// the measured peaks as extra "peak-feature" residuals.
//
// Why peak features: a brittle switch (the bond holds while |F| <= R, then drops) makes every curve
// residual a step function of the strength R. Its derivative is zero almost everywhere and infinite
// where a sample changes side, so a plain curve fit never moves R and a finite difference across a
// step is a huge, meaningless slope. The fit therefore (1) compares the model's strength for each
// test that failed (LawModel::peak_force / crush_force, continuous in θ for any model) with the
// measured peak force, (2) leaves the peak samples themselves out of the curve residuals (the peak
// feature stands for them), and (3) zeroes any finite-difference derivative of a curve sample
// that jumped between the two probes — the sample switched branch, its slope is not a gradient.
// This works for every LawModel, not only the base law.
//
// Weights and uncertainty: each test's samples are weighted by its own noise (estimate_noise), and
// the curve residuals and the peak features each get a variance factor estimated from their own
// residuals (leverage-corrected, iterated with the fit). Between-specimen scatter of strengths and
// stiffnesses shows up as these factors above 1; and because it also makes the samples of one curve
// correlated, each standard error is at least the test-clustered (sandwich) one.

#include <optional>
#include <string>
#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/features.hpp"
#include "bondlab/calibration/law_model.hpp"

namespace bondlab::calibration {

// The weights of a solve: the variance factors of the curves and the peaks, and the robust (Huber)
// weight of every curve sample.
struct JointFitWeights {
  double curve_scale = 1.0;
  double peak_scale = 1.0;
  std::vector<std::vector<double>> robust;  // per test, per sample (1: full weight)
};

struct JointFitOptions {
  bool peak_features = true;  // see above; off only to demonstrate why it is needed
  double huber = 3.0;         // Huber loss scale for curve residuals in noise units; <= 0: plain
  int max_iterations = 100;
  int variance_rounds = 2;  // refits with re-estimated variance factors and robust weights
  bool covariance = true;   // compute the parameter covariance (ceres::Covariance)
  // Start from these weights instead of unit ones (per test in the dataset's order): a bootstrap
  // replicate takes the full-data fit's, so that one solve gives it the estimator's own weighting.
  // With variance_rounds = 0 and no covariance the weights are then kept, not re-estimated.
  std::optional<JointFitWeights> weights;
};

struct TestFit {
  std::string test_id;
  std::vector<double> model;     // model force at each sample [N]
  std::vector<double> residual;  // measured − model at each sample [N]
  double rmse = 0.0;             // over all samples of the test [N]
  double sigma = 0.0;            // the noise level used as weight [N]
  bool peak_feature = false;     // a peak feature was used for this test
  double measured_peak = 0.0;    // [N]
  double model_peak = 0.0;       // [N]
};

struct JointFitResult {
  std::vector<ParameterSpec> parameters;  // the model's, in its order
  std::vector<double> values;             // θ
  // p×p row-major; rows and columns of fixed, at-bound and unidentified parameters are zero.
  std::vector<double> covariance;
  // Test-clustered (sandwich) standard errors, 0 where not estimated. `covariance` uses, per
  // parameter, the larger of this and the ceres::Covariance standard error (see joint_fit.cpp).
  std::vector<double> sandwich_standard_error;
  // Number of tests whose residuals depend on each parameter; intervals use a Student-t quantile
  // with informing_tests − 1 degrees of freedom (two tension tests say little about k_t's spread).
  std::vector<std::size_t> informing_tests;
  std::vector<bool> at_bound;    // free parameter ended on a bound: not identified
  std::vector<bool> identified;  // free, not at a bound, and the data constrain it
  std::vector<TestFit> tests;    // in the dataset's order
  double rmse = 0.0;             // over every sample [N]
  std::size_t sample_count = 0;  // samples in the likelihood (all of them)
  std::size_t peak_count = 0;    // peak features used
  std::size_t free_count = 0;    // free parameters
  JointFitWeights weights;       // those the last solve used
  double curve_scale = 1.0;      // sqrt of the curve variance factor
  double peak_scale = 1.0;       // sqrt of the peak-feature variance factor
  // Gaussian log-likelihood of all curve samples with σ_i = σ_test · ŝ (ŝ the maximum-likelihood
  // scale), and the information criteria with k = free_count + 1 (the scale ŝ).
  double log_likelihood = 0.0;
  double aic = 0.0;
  double bic = 0.0;
  bool converged = false;
  int iterations = 0;
  std::string message;

  [[nodiscard]] std::size_t size() const noexcept { return values.size(); }
  [[nodiscard]] double cov(std::size_t i, std::size_t j) const { return covariance[i * values.size() + j]; }
  // Standard error, nullopt when the parameter was not estimated (fixed, at a bound, unidentified).
  [[nodiscard]] std::optional<double> standard_error(std::size_t i) const;
  [[nodiscard]] std::size_t index(std::string_view name) const;
  [[nodiscard]] double value(std::string_view name) const { return values[index(name)]; }
};

// Fits `model` (its parameters' initial values, bounds and fixed flags) to `dataset`. `analysed`
// comes from analyse_dataset(dataset). Never throws for valid input; a failed solve is reported in
// `converged`/`message`.
[[nodiscard]] JointFitResult fit_joint(const LawModel& model, const Dataset& dataset,
                                       const std::vector<AnalysedTest>& analysed,
                                       const JointFitOptions& options = {});

}  // namespace bondlab::calibration
