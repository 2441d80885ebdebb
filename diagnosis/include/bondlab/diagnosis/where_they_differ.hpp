#pragma once
// Effects the base parameters partly absorb — a residual cohesion taken up by a larger μ, a softening
// by a lower strength, a pre-peak curvature by a lower stiffness — leave little misfit of their own
// once the base parameters have moved to mimic them: no segment stands out, and a criterion on the
// flagged segments misses them. The two explanations still differ somewhere (at F_n = 0 a residual
// cohesion leaves c_r, a larger μ leaves 0), and there the data decide. The segments where the
// candidate's fit and the simpler model's differ by at least kDifferBy noise σ (rms over the segment)
// are found; the simpler model is refitted on those samples alone — one law for all of them, then,
// test by test, the specimen's own stiffnesses and strengths (what specimen scatter varies; m, n, μ and
// the effects' parameters are the material's) — its best attempt at mimicking the effect there; and
// the candidate is compared with it on the same samples by the same effective-sample-size BIC as the
// search (diagnose.hpp). The candidate is one law fitted to everything, the simpler model refitted to
// just these samples and to each specimen: a candidate that still wins is neither a
// re-parametrisation of the base law nor specimen scatter (a shear stiffness that only seems to grow
// with F_n).

#include <string>
#include <vector>

#include "bondlab/calibration/extended_model.hpp"
#include "bondlab/calibration/joint_fit.hpp"

namespace bondlab::diagnosis {

// Two fits differ on a segment when their predictions there differ by this many noise σ (rms).
inline constexpr double kDifferBy = 1.0;

struct Disagreement {
  std::vector<std::string> segments;  // labels, as segment_label gives them
  std::size_t samples = 0;
  double n_effective = 0.0;
  double sse_candidate = 0.0;  // Σ (residual/σ)² over those samples
  double sse_simpler = 0.0;    // ... of the simpler model refitted on them, test by test
  double delta_bic = 0.0;  // candidate − simpler refitted there (< 0: the candidate explains them better)
};

// `simpler`: the model the candidate extends, with `simpler_fit` its fit to the whole dataset;
// `candidate_fit`: the candidate's, with `extra_parameters` more free parameters. `sigma`: each test's
// noise. Segments that are flagged in neither fit count as well as flagged ones.
[[nodiscard]] Disagreement compare_where_they_differ(
    const calibration::ExtendedLawModel& simpler, const calibration::JointFitResult& simpler_fit,
    const calibration::JointFitResult& candidate_fit, std::size_t extra_parameters,
    const calibration::Dataset& dataset, const std::vector<calibration::AnalysedTest>& analysed,
    const std::vector<double>& sigma, const calibration::JointFitOptions& joint);

}  // namespace bondlab::diagnosis
