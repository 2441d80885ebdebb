#pragma once
// Fitting the base law extended by effects (extended_model.hpp): the search that `bondlab calibrate
// --effects` and the diagnosis's candidates both go through.
//
// An effect's parameters enter through brittle switches and thresholds (a softening length, a
// slack): the misfit jumps wherever a failure moves past a sample, so a gradient method started at
// one guess stalls. The search therefore scans the newest effect's parameters for a basin, refines
// every free parameter derivative-free (a Nelder–Mead simplex, then a compass search) on the
// weighted curve misfit, and polishes with the joint least-squares fit (joint_fit.hpp).

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/extended_model.hpp"
#include "bondlab/calibration/joint_fit.hpp"

namespace bondlab::calibration {

// Samples caught between the measured failure and the model's, [begin, end) (empty when the test
// does not fail brittly, the model does not drop, or the two drops are far apart): their misfit is
// the specimen's strength mismatch, which the peak features carry; curve comparisons leave them out.
[[nodiscard]] std::pair<std::size_t, std::size_t> switch_gap(const AnalysedTest& a,
                                                             const std::vector<double>& model,
                                                             contactlaw::TestType type);

// The noise each test's samples were weighted with in `fit` (1 where none).
[[nodiscard]] std::vector<double> sigmas_of(const JointFitResult& fit);

// Base-parameter specs for extended fits: start at the fit's values, keep held ones held.
[[nodiscard]] std::vector<ParameterSpec> base_specs_from(const JointFitResult& fit);

// Σ ((measured − model)/σ_t)² over every curve sample (switch_gap samples left out), plus each
// failing test's peak as the joint fit's peak feature.
[[nodiscard]] double weighted_sse(const LawModel& model, std::span<const double> theta,
                                  const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                  const std::vector<double>& sigma);

// Start values for the newest effect of `model`: a scan of its parameters with everything else held.
[[nodiscard]] std::vector<double> scanned_start(const ExtendedLawModel& model, const Dataset& dataset,
                                                const std::vector<AnalysedTest>& analysed,
                                                const std::vector<double>& sigma);

// Derivative-free refinements of every free parameter on weighted_sse.
[[nodiscard]] std::vector<double> compass_search(const ExtendedLawModel& model, std::vector<double> theta,
                                                 const Dataset& dataset,
                                                 const std::vector<AnalysedTest>& analysed,
                                                 const std::vector<double>& sigma, int sweeps);
[[nodiscard]] std::vector<double> simplex_search(const ExtendedLawModel& model, std::vector<double> theta,
                                                 const Dataset& dataset,
                                                 const std::vector<AnalysedTest>& analysed,
                                                 const std::vector<double>& sigma, int max_evaluations);

// From a start: simplex and compass search, then the joint fit's polish; the search's point is kept
// when the polish made the curves worse. `model`'s start values are set to the searched point.
[[nodiscard]] JointFitResult search_and_polish(ExtendedLawModel& model, std::vector<double> start,
                                               const Dataset& dataset,
                                               const std::vector<AnalysedTest>& analysed,
                                               const std::vector<double>& sigma,
                                               const JointFitOptions& joint);

// The base law extended by the given effects, fitted to the data (`bondlab calibrate --effects`):
// started from a calibration of the base law, each effect added in turn through the search above,
// the last fit with its covariance.
struct ExtendedCalibration {
  JointFitResult fit;                             // θ = the nine base parameters, then the effects'
  contactlaw::BondParameters parameters;          // the base part of θ
  std::vector<contactlaw::ActiveEffect> effects;  // the effects with their fitted values
};
// `starts[k]`, when given and not empty, starts effect k there instead of the scan (a staged estimate,
// rotation_fit.hpp).
[[nodiscard]] ExtendedCalibration fit_with_effects(const Dataset& dataset, const CalibrationResult& base,
                                                   const std::vector<const contactlaw::Effect*>& effects,
                                                   const JointFitOptions& options = {},
                                                   const std::vector<std::vector<double>>& starts = {});

}  // namespace bondlab::calibration
