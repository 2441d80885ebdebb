#pragma once
// What the joint fit's covariance says, in the form a user reads: standard errors, 95 % intervals,
// the correlation matrix and the pairs that are strongly correlated (m and n of Eq. 1 always are:
// both bend the same envelope), and which parameters the data do not identify.

#include <optional>
#include <string>
#include <vector>

#include "bondlab/calibration/joint_fit.hpp"

namespace bondlab::calibration {

struct ParameterEstimate {
  std::string name;
  std::string unit;
  double value = 0.0;
  std::optional<double> standard_error;  // nullopt: not estimated (fixed, at a bound, not identified)
  std::optional<double> ci95_low, ci95_high;
  std::size_t degrees_of_freedom = 0;  // of the t quantile used for the interval
  bool fixed = false;
  bool at_bound = false;
  bool identified = false;
  std::string note;
};

struct CorrelatedPair {
  std::string first, second;
  double correlation = 0.0;
};

struct Uncertainty {
  std::vector<ParameterEstimate> parameters;
  std::vector<std::string> correlation_names;       // the estimated parameters, in order
  std::vector<double> correlation;                  // row-major over correlation_names
  std::vector<CorrelatedPair> strongly_correlated;  // |ρ| >= threshold, strongest first
};

// 95 % intervals are value ± t·stderr, t the Student quantile (distributions::student_t_quantile) with
// (tests informing the parameter − 1) degrees of freedom (tests are the independent units), clipped
// to the parameter's bounds.
[[nodiscard]] Uncertainty summarise_uncertainty(const JointFitResult& fit, double strong_correlation = 0.9);

}  // namespace bondlab::calibration
