#pragma once
// The misfit of simulated triaxial curves to measured ones, per σ3 and segment of the measured
// curve (pre_peak, peak, softening, residual: campaign/measured.hpp), weighted by a noise model
// from the replicate samples, so that the scatter between specimens is not fitted as physics.
//
// At each measured point k of a curve the model is the mean m_k of the R replicate samples' curves
// (interpolated at the measured strain). The noise of the difference m_k − y_k has three parts:
//   specimen scatter  s_rep² (1 + 1/R): the replicates' variance at the start point, pooled over the
//                     segment (the measured specimen is one more draw; the model's mean has s²/R);
//   measurement noise s_meas²: from the measured curve's second differences (smooth curves: ~0);
//   resolution floor  0.5 % of the curve's peak q, 0.5 % of its range of ε_v.
// A segment's term is z² = mean_k (m_k − y_k)² / V over its points, for q and for ε_v: with the
// right parameters it is of order one whatever the number of points (the points of one specimen's
// curve are not independent: its whole segment lies above or below the mean together). The
// objective is the sum of the terms.

#include <cstddef>
#include <string>
#include <vector>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/dem/biaxial.hpp"

namespace bondlab::specimen {

// The simulated curves at one σ3: one series per replicate sample.
struct CurveSet {
  double sigma3 = 0.0;
  std::vector<std::vector<dem::SeriesRow>> replicates;
};

// The noise of one σ3 and segment [Pa for q, − for ε_v], as standard deviations.
struct NoiseTerm {
  double sigma3 = 0.0;
  campaign::TriaxialSegment segment = campaign::TriaxialSegment::all;
  double replicate_q = 0.0, replicate_volumetric = 0.0;      // s_rep
  double measurement_q = 0.0, measurement_volumetric = 0.0;  // s_meas
  double floor_q = 0.0, floor_volumetric = 0.0;              // resolution floor
  double total_q = 0.0, total_volumetric = 0.0;              // sqrt(V)
};

struct NoiseModel {
  std::size_t replicates = 0;
  std::vector<NoiseTerm> terms;  // per measured curve, per segment with points
  [[nodiscard]] const NoiseTerm* find(double sigma3, campaign::TriaxialSegment segment) const;
};

// The noise model from the replicate curves at the start point (one CurveSet per measured curve, in
// the measured order).
[[nodiscard]] NoiseModel estimate_noise(const std::vector<campaign::MeasuredCurve>& measured,
                                        const std::vector<CurveSet>& start, double residual_window);

struct SegmentMisfit {
  double sigma3 = 0.0;
  campaign::TriaxialSegment segment = campaign::TriaxialSegment::all;  // all: rmse only, no z²
  std::size_t points = 0;
  double rmse_q = 0.0, rmse_volumetric = 0.0;  // of the replicates' mean curve [Pa], [−]
  double z2_q = 0.0, z2_volumetric = 0.0;      // the noise-weighted terms
};

struct Misfit {
  std::vector<SegmentMisfit> segments;  // per measured curve: its segments with points, then "all"
  double objective = 0.0;               // sum of the z² terms
  std::size_t terms = 0;                // how many z² terms
};

// The misfit of the model's curves (one CurveSet per measured curve, in the measured order).
[[nodiscard]] Misfit misfit(const std::vector<campaign::MeasuredCurve>& measured,
                            const std::vector<CurveSet>& model, const NoiseModel& noise,
                            double residual_window);

// The replicates' mean curve at the measured strains (NaN beyond the shortest replicate).
[[nodiscard]] std::vector<double> mean_curve(const campaign::MeasuredCurve& measured, const CurveSet& model,
                                             bool volumetric);

}  // namespace bondlab::specimen
