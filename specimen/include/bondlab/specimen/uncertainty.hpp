#pragma once
// The fitted values of a specimen-level calibration with their 95 % intervals and correlations,
// from a local quadratic fit of the objective over the evaluated candidates.
//
// The objective J is a sum of z² terms, each of order one at the right parameters (misfit.hpp), so
// it is read as −2 log L: near its minimum J(u) ≈ J* + ½ (u − u*)ᵀ H (u − u*), and the covariance of
// the estimate is 2 H⁻¹, inflated by J*/(terms − d) when the misfit at the minimum exceeds what the
// noise model allows (as a residual variance scales a least-squares covariance). The quadratic is
// fitted by least squares, in the unit box, to the best half of the successful evaluations (at least
// twice its number of coefficients): the evaluations near the minimum, where CMA-ES concentrates
// them. Its minimum is the estimate when H is positive definite and the minimum lies within the
// points used; otherwise the best evaluated candidate is. Without a positive definite H, the spread
// of the last generation (CMA-ES's search distribution, not a confidence interval) is reported,
// and said so.

#include <string>
#include <vector>

#include "bondlab/specimen/fit.hpp"

namespace bondlab::specimen {

struct Estimates {
  std::string method;         // "local quadratic fit" or "search spread (...)"
  std::string estimate_from;  // "minimum of the quadratic" or "best evaluated candidate"
  bool interval = false;      // ci95 is a confidence interval (positive definite quadratic)
  std::vector<double> value, sd, low95, high95;  // per free parameter, SI
  std::vector<bool> at_bound;                    // the estimate or its interval reaches the box
  std::vector<std::vector<double>> correlation;  // d × d
  std::size_t points = 0;                        // evaluations the quadratic was fitted to
  double scale = 1.0;                            // the inflation of the covariance
  double objective_at_estimate = 0.0;            // of the quadratic (or the best evaluation)
};

[[nodiscard]] Estimates estimate_parameters(const SpecimenSetup& setup, const FitResult& fit);

}  // namespace bondlab::specimen
