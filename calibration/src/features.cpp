#include "bondlab/calibration/features.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "bondlab/calibration/noise.hpp"

namespace bondlab::calibration {

namespace {

struct LineResidual {
  double u, f, u_scale, inverse_sigma;
  template <class T>
  bool operator()(const T* const x, T* residual) const {
    // x[0]: intercept [N]; x[1]: slope in N per u_scale — scaled so both unknowns are O(force).
    residual[0] = (T(f) - x[0] - x[1] * T(u / u_scale)) * T(inverse_sigma);
    return true;
  }
};

double median_of(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

LineFit fit_line(const contactlaw::RodCurve& curve, IndexRange range, double sigma) {
  LineFit fit;
  const auto& u = curve.displacement;
  const auto& f = curve.force;
  range.end = std::min(range.end, f.size());
  if (range.size() < 2) return fit;
  const double u_scale = std::max(u[range.end - 1], 1e-30);
  // Ordinary least squares first: the start point and, for clean data, already the answer.
  double su = 0, sf = 0, suu = 0, suf = 0;
  const auto count = static_cast<double>(range.size());
  for (std::size_t i = range.begin; i < range.end; ++i) {
    const double x = u[i] / u_scale;
    su += x;
    sf += f[i];
    suu += x * x;
    suf += x * f[i];
  }
  const double denominator = count * suu - su * su;
  if (!(denominator > 0.0)) return fit;
  double x[2] = {(sf * suu - su * suf) / denominator, (count * suf - su * sf) / denominator};
  if (range.size() > 2) {
    ceres::Problem problem;
    for (std::size_t i = range.begin; i < range.end; ++i) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LineResidual, 1, 2>(
                                   new LineResidual{u[i], f[i], u_scale, 1.0 / sigma}),
                               new ceres::HuberLoss(2.0), x);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 50;
    options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
  }
  double ss = 0.0;
  for (std::size_t i = range.begin; i < range.end; ++i) {
    const double r = f[i] - x[0] - x[1] * u[i] / u_scale;
    ss += r * r;
  }
  const double s2 = range.size() > 2 ? ss / (count - 2.0) : 0.0;
  fit.intercept = x[0];
  fit.slope = x[1] / u_scale;
  fit.slope_stderr = std::sqrt(s2 * count / denominator) / u_scale;
  return fit;
}

AnalysedTest analyse_test(const MeasuredTest& test) {
  AnalysedTest out;
  const auto& curve = test.curve;
  auto& ft = out.features;
  ft.noise = estimate_noise(curve);
  ft.sigma = weighting_noise(curve, ft.noise);
  out.segments = analyse_curve(curve, ft.noise);
  const auto& s = out.segments;
  const IndexRange elastic = curve.type == contactlaw::TestType::compression
                                 ? s.elastic
                                 : IndexRange{0, s.pre_peak.end + s.peak.size()};
  const LineFit line = fit_line(curve, elastic, ft.sigma);
  ft.stiffness = line.slope;
  ft.stiffness_stderr = line.slope_stderr;
  ft.intercept = line.intercept;
  ft.has_peak = s.has_peak;
  ft.peak_force = curve.force[s.peak_index];
  ft.peak_stderr = ft.sigma;
  ft.peak_displacement = curve.displacement[s.peak_index];
  if (s.has_peak && s.brittle && curve.type != contactlaw::TestType::compression) {
    // Local line over the last (up to) 20 samples up to and including the peak sample.
    constexpr std::size_t kWindow = 20;
    const std::size_t end = s.peak_index + 1;
    const std::size_t begin = end > kWindow ? end - kWindow : 0;
    if (end - begin >= 5) {
      const auto& u = curve.displacement;
      const auto& f = curve.force;
      const auto count = static_cast<double>(end - begin);
      double mean_u = 0, mean_f = 0;
      for (std::size_t i = begin; i < end; ++i) {
        mean_u += u[i];
        mean_f += f[i];
      }
      mean_u /= count;
      mean_f /= count;
      double s_uu = 0, s_uf = 0;
      for (std::size_t i = begin; i < end; ++i) {
        s_uu += (u[i] - mean_u) * (u[i] - mean_u);
        s_uf += (u[i] - mean_u) * (f[i] - mean_f);
      }
      if (s_uu > 0.0) {
        const double slope = s_uf / s_uu;
        const double at = u[s.peak_index];
        double ss = 0.0;
        for (std::size_t i = begin; i < end; ++i) {
          const double r = f[i] - (mean_f + slope * (u[i] - mean_u));
          ss += r * r;
        }
        const double s2 = ss / (count - 2.0);
        ft.peak_force = mean_f + slope * (at - mean_u);
        ft.peak_stderr = std::max(std::sqrt(s2 * (1.0 / count + (at - mean_u) * (at - mean_u) / s_uu)),
                                  weighting_noise(curve, 0.0));
      }
    }
  }
  if (s.has_residual) {
    ft.has_residual = true;
    ft.residual_force = median_of({curve.force.begin() + static_cast<std::ptrdiff_t>(s.residual.begin),
                                   curve.force.begin() + static_cast<std::ptrdiff_t>(s.residual.end)});
    ft.residual_stderr = 1.2533 * ft.sigma / std::sqrt(static_cast<double>(s.residual.size()));
  }
  return out;
}

std::vector<AnalysedTest> analyse_dataset(const Dataset& dataset) {
  std::vector<AnalysedTest> out;
  out.reserve(dataset.tests.size());
  for (const auto& test : dataset.tests) out.push_back(analyse_test(test));
  return out;
}

}  // namespace bondlab::calibration
