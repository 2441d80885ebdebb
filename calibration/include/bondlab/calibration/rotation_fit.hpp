#pragma once
// Stage 2 for the rolling direction: bond_rolling's parameters read from the torsion tests' moment
// curves, as the base law's are from its tests: k_r the median slope of the elastic branches, M_b0,
// m_r, n_r the peak moments' envelope of Eq. 1's form, M_b(F_n) = M_b0 (1 + m_r F_n/R_tb)^n_r (the
// same fit as R_s0, m, n on the shear peaks, without a friction cap). They start the joint fit of the
// law with bond_rolling, instead of a blind scan of its four parameters.

#include <optional>
#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/features.hpp"
#include "bondlab/calibration/joint_fit.hpp"
#include "bondlab/calibration/uncertainty.hpp"

namespace bondlab::calibration {

// Whether the dataset holds rotation tests (their moment views).
[[nodiscard]] bool has_rotation_tests(const Dataset& dataset);

// {k_r, M_b0, m_r, n_r} from the pure torsion tests' moment views (shear_torsion tests fail on the
// ellipse, below M_b: they are left to the joint fit); nullopt without a torsion test whose moment
// rises and drops. m_r and n_r are kept at `m_r`, `n_r` without peaks at two normal forces > 0.
[[nodiscard]] std::optional<std::vector<double>> staged_rolling(const Dataset& dataset,
                                                                const std::vector<AnalysedTest>& analysed,
                                                                double R_tb, double m_r = 1.0,
                                                                double n_r = 0.3);

// m_r and n_r lie on the same curved ridge as m and n of Eq. 1 (both bend one envelope): their
// linearised intervals are widened to cover the profile-likelihood interval on the torsion peaks
// (envelope_profile_interval), as calibrate does for m and n on the shear peaks. `fit` is the law with
// bond_rolling; nothing changes without torsion peaks at more than three points.
void widen_rolling_to_profile(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                              const JointFitResult& fit, Uncertainty& uncertainty);

}  // namespace bondlab::calibration
