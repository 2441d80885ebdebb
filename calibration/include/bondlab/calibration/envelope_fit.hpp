#pragma once
// Stage 2 of the calibration: the strength parameters from the per-test features.
//   * R_s0, m, n of Eq. 1 fitted (Ceres, bounds R_s0 > 0, m >= 0, 0 < n <= 1, Huber loss) to the
//     (F_n, peak shear force) points, R_tb and μ held;
//   * μ from the residual plateaus of the shear tests with F_n > 0 (least squares through 0);
//   * R_tb and R_cb from the tension peaks and the compression crushing points (means).

#include <array>
#include <optional>
#include <vector>

#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

struct PeakPoint {
  double normal_force = 0.0;  // [N]
  double peak = 0.0;          // [N]
  double sigma = 1.0;         // its uncertainty [N]
};

struct EnvelopeFitOptions {
  double R_tb = 0.0;                             // held [N], > 0
  double mu = 0.0;                               // held, for the friction cap
  std::array<double, 3> initial{0.0, 1.0, 0.3};  // R_s0, m, n; R_s0 <= 0 means "from the data"
  std::array<bool, 3> fixed{false, false, false};
};

struct EnvelopeFit {
  std::array<double, 3> values{};      // R_s0, m, n
  std::array<double, 9> covariance{};  // 3x3 row-major, scaled by the residual variance; 0 for fixed
  double residual_variance = 1.0;      // SSR/(N - p) in units of the points' sigma (1 when N <= p)
  bool converged = false;
  // R_sb(F_n) of the fitted envelope and its standard error (delta method), for plots.
  [[nodiscard]] double peak(double f_n, double R_tb, double mu) const;
  [[nodiscard]] double peak_stderr(double f_n, double R_tb, double mu) const;
};

[[nodiscard]] EnvelopeFit fit_envelope(const std::vector<PeakPoint>& points,
                                       const EnvelopeFitOptions& options);

// Profile-likelihood 95 % interval of one exponent of Eq. 1 (`which`: 1 for m, 2 for n) on the shear
// peaks, by plain weighted least squares: every value whose best fit of the other two parameters
// raises the sum of squares by at most t²(N − 3) times its residual variance. Unlike value ± t·stderr
// it follows the curved m–n ridge (a banana, on which a linearised interval is too short on one
// side). `estimate` (R_s0, m, n) starts the search. nullopt with three peaks or fewer. The search
// stops at `limit` (an end not reached there is reported at `limit`).
struct ProfileInterval {
  double low = 0.0, high = 0.0;
};
[[nodiscard]] std::optional<ProfileInterval> envelope_profile_interval(const std::vector<PeakPoint>& points,
                                                                       double R_tb, double mu,
                                                                       const std::array<double, 3>& estimate,
                                                                       std::size_t which, double limit);

struct ScalarEstimate {
  double value = 0.0;
  double stderr_ = 0.0;
  std::size_t count = 0;
};
// μ from (F_n, residual) pairs with F_n > 0: Σ F_n r / Σ F_n²; nullopt without such pairs.
[[nodiscard]] std::optional<ScalarEstimate> fit_friction(
    const std::vector<std::array<double, 2>>& normal_and_residual);
// Mean and standard error of the mean.
[[nodiscard]] std::optional<ScalarEstimate> mean_estimate(const std::vector<double>& values);

}  // namespace bondlab::calibration
