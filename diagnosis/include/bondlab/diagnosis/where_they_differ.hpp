#pragma once
// Effects the base parameters partly absorb — a residual cohesion taken up by a larger μ, a softening
// by a lower strength, a pre-peak curvature by a lower stiffness — leave little misfit of their own
// once the base parameters have moved to mimic them: no segment stands out, and a criterion on the
// flagged segments misses them. The two explanations still differ somewhere (at F_n = 0 a residual
// cohesion leaves c_r, a larger μ leaves 0), and there the data decide. The segments where the
// candidate's fit and the simpler model's differ by at least kDifferBy noise σ (rms over the segment)
// are found; both explanations are refitted on those samples alone — one law for all of them, then,
// test by test, the specimen's own stiffnesses and strengths (what specimen scatter varies; m, n, μ and
// the effects' parameters are the material's) — the simpler one's best attempt at mimicking the effect
// there, and the candidate's on the same terms; and the two are compared on those samples by the same
// effective-sample-size BIC as the search (diagnose.hpp). A candidate that still wins is neither a
// re-parametrisation of the base law nor specimen scatter (a shear stiffness that only seems to grow
// with F_n, which each specimen's own k_s explains as well).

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
  double sse_candidate = 0.0;  // Σ (residual/σ)² over those samples, the candidate refitted there
  double sse_simpler = 0.0;    // ... the simpler model refitted there
  double delta_bic = 0.0;  // candidate − simpler refitted there (< 0: the candidate explains them better)
};

// `simpler`: the model the candidate extends, with `simpler_fit` its fit to the whole dataset (its
// θ in the model's order); `candidate` and `candidate_fit` the same for the candidate. `sigma`: each
// test's noise. Segments that are flagged in neither fit count as well as flagged ones.
[[nodiscard]] Disagreement compare_where_they_differ(
    const calibration::ExtendedLawModel& simpler, const calibration::JointFitResult& simpler_fit,
    const calibration::ExtendedLawModel& candidate, const calibration::JointFitResult& candidate_fit,
    const calibration::Dataset& dataset, const std::vector<calibration::AnalysedTest>& analysed,
    const std::vector<double>& sigma, const calibration::JointFitOptions& joint);

}  // namespace bondlab::diagnosis
