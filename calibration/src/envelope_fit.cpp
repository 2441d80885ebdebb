#include "bondlab/calibration/envelope_fit.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "bondlab/common/distributions.hpp"

namespace bondlab::calibration {

namespace {

template <class T>
T eq1(const T& R_s0, const T& m, const T& n, double f_n, double R_tb, double mu) {
  // Eq. 1 (bond intact, -R_tb < F_n <= R_cb) with the friction cap of contactlaw::peak_shear_strength.
  if (f_n <= 0.0) return R_s0;
  const T power = R_s0 * pow(T(1.0) + m * T(f_n / R_tb), n);
  const T friction = T(mu * f_n);
  return power > friction ? power : friction;
}

struct PeakResidual {
  double f_n, peak, sigma, R_tb, mu, scale;
  template <class T>
  bool operator()(const T* const x, T* residual) const {
    // x[0] is R_s0 / scale, so that all three unknowns are O(1).
    residual[0] = (eq1(x[0] * T(scale), x[1], x[2], f_n, R_tb, mu) - T(peak)) / T(sigma);
    return true;
  }
};

}  // namespace

double EnvelopeFit::peak(double f_n, double R_tb, double mu) const {
  return eq1(values[0], values[1], values[2], f_n, R_tb, mu);
}

double EnvelopeFit::peak_stderr(double f_n, double R_tb, double mu) const {
  // Gradient by central differences, then g' C g.
  std::array<double, 3> g{};
  for (std::size_t j = 0; j < 3; ++j) {
    const double h = 1e-6 * std::max(std::fabs(values[j]), 1e-3);
    auto plus = values;
    auto minus = values;
    plus[j] += h;
    minus[j] -= h;
    g[j] =
        (eq1(plus[0], plus[1], plus[2], f_n, R_tb, mu) - eq1(minus[0], minus[1], minus[2], f_n, R_tb, mu)) /
        (2 * h);
  }
  double variance = 0.0;
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t b = 0; b < 3; ++b) variance += g[a] * covariance[3 * a + b] * g[b];
  }
  return std::sqrt(std::max(variance, 0.0));
}

namespace {

// R_s0's scale (so that all three unknowns are O(1)): its start value, or from the data: the mean
// peak at F_n <= 0, else the smallest peak.
double envelope_scale(const std::vector<PeakPoint>& points, const EnvelopeFitOptions& options) {
  double scale = options.initial[0];
  if (!(scale > 0.0)) {
    double sum = 0.0;
    int count = 0;
    double smallest = points.front().peak;
    for (const auto& p : points) {
      smallest = std::min(smallest, p.peak);
      if (p.normal_force <= 0.0) {
        sum += p.peak;
        ++count;
      }
    }
    scale = count > 0 ? sum / count : smallest;
  }
  return std::max(scale, 1e-9);
}

// One Huber-weighted residual per peak on the unknowns x (R_s0/scale, m, n), within their bounds.
void add_peak_residuals(ceres::Problem& problem, const std::vector<PeakPoint>& points,
                        const EnvelopeFitOptions& options, double scale, double* x) {
  for (const auto& p : points) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PeakResidual, 1, 3>(new PeakResidual{
                                 p.normal_force, p.peak, p.sigma, options.R_tb, options.mu, scale}),
                             new ceres::HuberLoss(3.0), x);
  }
  problem.SetParameterLowerBound(x, 0, 1e-9);
  problem.SetParameterLowerBound(x, 1, 0.0);
  problem.SetParameterLowerBound(x, 2, 1e-6);
  problem.SetParameterUpperBound(x, 2, 1.0);
}

ceres::Solver::Options envelope_solver_options() {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = 200;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.num_threads = 1;
  return solver;
}

// The residual variance of the fitted envelope (per degree of freedom, 1 without any).
double envelope_residual_variance(const EnvelopeFit& fit, const std::vector<PeakPoint>& points,
                                  const EnvelopeFitOptions& options, double free_count) {
  double ss = 0.0;
  for (const auto& p : points) {
    const double r =
        (eq1(fit.values[0], fit.values[1], fit.values[2], p.normal_force, options.R_tb, options.mu) -
         p.peak) /
        p.sigma;
    ss += r * r;
  }
  const auto count = static_cast<double>(points.size());
  return count > free_count ? ss / (count - free_count) : 1.0;
}

// The covariance of (R_s0, m, n) from the solved problem, scaled back and by the residual variance
// (zeros where it cannot be computed).
void envelope_covariance(EnvelopeFit& fit, ceres::Problem& problem, double* x, double scale) {
  fit.covariance.fill(0.0);
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;
  covariance_options.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks{{x, x}};
  if (covariance.Compute(blocks, &problem)) {
    double c[9];
    covariance.GetCovarianceBlock(x, x, c);
    for (std::size_t a = 0; a < 3; ++a) {
      for (std::size_t b = 0; b < 3; ++b) {
        const double sa = a == 0 ? scale : 1.0;
        const double sb = b == 0 ? scale : 1.0;
        fit.covariance[3 * a + b] = c[3 * a + b] * sa * sb * fit.residual_variance;
      }
    }
  }
}

}  // namespace

EnvelopeFit fit_envelope(const std::vector<PeakPoint>& points, const EnvelopeFitOptions& options) {
  EnvelopeFit best;
  if (points.empty() || !(options.R_tb > 0.0)) return best;
  const double scale = envelope_scale(points, options);
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<int> fixed;
  for (int j = 0; j < 3; ++j) {
    if (options.fixed[static_cast<std::size_t>(j)]) fixed.push_back(j);
  }
  // Eq. 1 is not convex in (m, n): a few starts for n, the best kept.
  const std::array<double, 3> n_starts{options.initial[2], 0.6, 0.1};
  for (const double n_start : n_starts) {
    double x[3] = {options.fixed[0] ? options.initial[0] / scale : 1.0, options.initial[1],
                   options.fixed[2] ? options.initial[2] : n_start};
    if (fixed.size() == 3) {
      best.values = {x[0] * scale, x[1], x[2]};
      best.converged = true;
      return best;
    }
    ceres::Problem problem;
    add_peak_residuals(problem, points, options, scale, x);
    if (!fixed.empty()) problem.SetManifold(x, new ceres::SubsetManifold(3, fixed));
    ceres::Solver::Summary summary;
    ceres::Solve(envelope_solver_options(), &problem, &summary);
    if (!(summary.final_cost < best_cost)) continue;
    best_cost = summary.final_cost;
    best.values = {x[0] * scale, x[1], x[2]};
    best.converged = summary.IsSolutionUsable();
    best.residual_variance =
        envelope_residual_variance(best, points, options, static_cast<double>(3 - fixed.size()));
    envelope_covariance(best, problem, x, scale);
  }
  return best;
}

namespace {

struct PlainFit {
  double ssr = std::numeric_limits<double>::infinity();
  std::array<double, 3> values{};
};

// Plain weighted least squares of Eq. 1 on the peaks, parameter `fixed` (3: none) held at its start.
PlainFit plain_fit(const std::vector<PeakPoint>& points, double R_tb, double mu,
                   const std::array<double, 3>& start, std::size_t fixed) {
  const double scale = std::max(start[0], 1e-9);
  double x[3] = {start[0] / scale, start[1], start[2]};
  ceres::Problem problem;
  for (const auto& p : points) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PeakResidual, 1, 3>(
                                 new PeakResidual{p.normal_force, p.peak, p.sigma, R_tb, mu, scale}),
                             nullptr, x);
  }
  problem.SetParameterLowerBound(x, 0, 1e-9);
  problem.SetParameterLowerBound(x, 1, 0.0);
  problem.SetParameterLowerBound(x, 2, 1e-6);
  problem.SetParameterUpperBound(x, 2, 1.0);
  if (fixed < 3) problem.SetManifold(x, new ceres::SubsetManifold(3, {static_cast<int>(fixed)}));
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = 100;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  PlainFit out;
  if (!summary.IsSolutionUsable()) return out;
  out.ssr = 2.0 * summary.final_cost;
  out.values = {x[0] * scale, x[1], x[2]};
  return out;
}

}  // namespace

std::optional<ProfileInterval> envelope_profile_interval(const std::vector<PeakPoint>& points, double R_tb,
                                                         double mu, const std::array<double, 3>& estimate,
                                                         std::size_t which, double limit) {
  constexpr std::size_t kParameters = 3;
  if (points.size() <= kParameters || (which != 1 && which != 2) || !(R_tb > 0.0)) return std::nullopt;
  const auto best = plain_fit(points, R_tb, mu, estimate, kParameters);
  if (!std::isfinite(best.ssr)) return std::nullopt;
  const std::size_t dof = points.size() - kParameters;
  const double t = distributions::student_t_quantile(0.975, static_cast<double>(dof));
  const double threshold = best.ssr * (1.0 + t * t / static_cast<double>(dof));
  const double lower = which == 1 ? 0.0 : 1e-6;
  const double upper = which == 1 ? limit : 1.0;
  const double centre = best.values[which];
  ProfileInterval interval{centre, centre};
  for (const double direction : {-1.0, 1.0}) {
    // Step outwards, doubling, from the optimum until the profile leaves the region or a bound is
    // reached; each fit starts from the last one inside, so that it follows the ridge.
    auto inside = best.values;
    double step = std::max(0.02 * std::fabs(centre), 1e-3);
    double outside = std::numeric_limits<double>::quiet_NaN();
    constexpr int kDoublings = 16;
    for (int k = 0; k < kDoublings; ++k) {
      const double q = std::clamp(centre + direction * step, lower, upper);
      auto start = inside;
      start[which] = q;
      const auto fit = plain_fit(points, R_tb, mu, start, which);
      if (fit.ssr > threshold) {
        outside = q;
        break;
      }
      inside = fit.values;
      inside[which] = q;
      if (q == lower || q == upper) break;
      step *= 2.0;
    }
    double in = inside[which];
    if (std::isfinite(outside)) {
      constexpr int kBisections = 30;
      for (int k = 0; k < kBisections; ++k) {
        const double q = 0.5 * (in + outside);
        auto start = inside;
        start[which] = q;
        const auto fit = plain_fit(points, R_tb, mu, start, which);
        if (fit.ssr > threshold) {
          outside = q;
        } else {
          in = q;
          inside = fit.values;
          inside[which] = q;
        }
      }
    }
    (direction < 0.0 ? interval.low : interval.high) = in;
  }
  return interval;
}

std::optional<ScalarEstimate> fit_friction(const std::vector<std::array<double, 2>>& pairs) {
  double sxy = 0.0, sxx = 0.0;
  std::size_t count = 0;
  for (const auto& [f_n, r] : pairs) {
    if (!(f_n > 0.0)) continue;
    sxy += f_n * r;
    sxx += f_n * f_n;
    ++count;
  }
  if (count == 0) return std::nullopt;
  ScalarEstimate out;
  out.value = std::max(0.0, sxy / sxx);
  out.count = count;
  double ss = 0.0;
  for (const auto& [f_n, r] : pairs) {
    if (f_n > 0.0) ss += (r - out.value * f_n) * (r - out.value * f_n);
  }
  out.stderr_ = count > 1 ? std::sqrt(ss / static_cast<double>(count - 1) / sxx) : 0.0;
  return out;
}

std::optional<ScalarEstimate> mean_estimate(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  ScalarEstimate out;
  out.count = values.size();
  double sum = 0.0;
  for (const double v : values) sum += v;
  out.value = sum / static_cast<double>(values.size());
  double ss = 0.0;
  for (const double v : values) ss += (v - out.value) * (v - out.value);
  out.stderr_ =
      values.size() > 1
          ? std::sqrt(ss / static_cast<double>(values.size() - 1) / static_cast<double>(values.size()))
          : 0.0;
  return out;
}

}  // namespace bondlab::calibration
