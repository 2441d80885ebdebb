#include "bondlab/specimen/uncertainty.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace bondlab::specimen {
namespace {

constexpr double kZ95 = 1.959963984540054;  // the normal distribution's 97.5 % quantile

// The quadratic's terms at u: 1, u_i, and ½ u_i² / u_i u_j (i < j), so that its coefficients are b and H.
Eigen::VectorXd quadratic_terms(const std::vector<double>& u) {
  const auto d = static_cast<Eigen::Index>(u.size());
  Eigen::VectorXd t(1 + d + d * (d + 1) / 2);
  Eigen::Index k = 0;
  t(k++) = 1.0;
  for (const double v : u) t(k++) = v;
  for (Eigen::Index i = 0; i < d; ++i)
    for (Eigen::Index j = i; j < d; ++j) t(k++) = i == j ? 0.5 * u[i] * u[i] : u[i] * u[j];
  return t;
}

struct Quadratic {
  bool ok = false;
  Eigen::VectorXd b;
  Eigen::MatrixXd H;
  double c = 0.0;
  std::vector<std::size_t> used;
};

Quadratic fit_quadratic(const FitResult& fit, std::size_t d) {
  std::vector<std::size_t> ok;
  for (std::size_t k = 0; k < fit.evaluations.size(); ++k)
    if (fit.evaluations[k].ok) ok.push_back(k);
  std::sort(ok.begin(), ok.end(), [&](std::size_t a, std::size_t b) {
    return fit.evaluations[a].fitness < fit.evaluations[b].fitness;
  });
  const std::size_t coefficients = 1 + d + d * (d + 1) / 2;
  Quadratic q;
  const std::size_t n = std::min(ok.size(), std::max(2 * coefficients, (ok.size() + 1) / 2));
  if (n < coefficients + 2) return q;
  q.used.assign(ok.begin(), ok.begin() + static_cast<std::ptrdiff_t>(n));
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(coefficients));
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (std::size_t r = 0; r < n; ++r) {
    A.row(static_cast<Eigen::Index>(r)) = quadratic_terms(fit.evaluations[q.used[r]].unit).transpose();
    y(static_cast<Eigen::Index>(r)) = fit.evaluations[q.used[r]].fitness;
  }
  const Eigen::VectorXd coef = A.colPivHouseholderQr().solve(y);
  const auto dd = static_cast<Eigen::Index>(d);
  q.c = coef(0);
  q.b = coef.segment(1, dd);
  q.H = Eigen::MatrixXd::Zero(dd, dd);
  Eigen::Index k = 1 + dd;
  for (Eigen::Index i = 0; i < dd; ++i)
    for (Eigen::Index j = i; j < dd; ++j) q.H(i, j) = q.H(j, i) = coef(k++);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(q.H);
  q.ok = eigen.eigenvalues().minCoeff() > 0.0 && std::isfinite(eigen.eigenvalues().maxCoeff());
  return q;
}

// The search spread: mean and covariance of the last generation's successful candidates.
Eigen::MatrixXd last_generation_covariance(const FitResult& fit, std::size_t d) {
  const int last = fit.evaluations.back().generation;
  std::vector<const Evaluation*> members;
  for (const auto& e : fit.evaluations)
    if (e.generation == last && e.ok) members.push_back(&e);
  const auto dd = static_cast<Eigen::Index>(d);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(dd, dd);
  if (members.size() < 2) return cov;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dd);
  for (const auto* e : members) mean += Eigen::Map<const Eigen::VectorXd>(e->unit.data(), dd);
  mean /= static_cast<double>(members.size());
  for (const auto* e : members) {
    const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(e->unit.data(), dd) - mean;
    cov += v * v.transpose();
  }
  return cov / static_cast<double>(members.size() - 1);
}

void fill_intervals(Estimates& out, const SpecimenSetup& setup, const std::vector<double>& unit,
                    const Eigen::MatrixXd& cov) {
  const std::size_t d = setup.free.size();
  out.correlation.assign(d, std::vector<double>(d, 0.0));
  for (std::size_t i = 0; i < d; ++i) {
    const auto& p = setup.free[i];
    const double width = p.high - p.low;
    const auto ii = static_cast<Eigen::Index>(i);
    out.value.push_back(p.settable(p.low + unit[i] * width));
    out.sd.push_back(std::sqrt(std::max(cov(ii, ii), 0.0)) * width);
    out.low95.push_back(out.value[i] - kZ95 * out.sd[i]);
    out.high95.push_back(out.value[i] + kZ95 * out.sd[i]);
    out.at_bound.push_back(out.low95[i] <= p.low || out.high95[i] >= p.high);
    for (std::size_t j = 0; j < d; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double norm = std::sqrt(cov(ii, ii) * cov(jj, jj));
      out.correlation[i][j] = norm > 0.0 ? cov(ii, jj) / norm : (i == j ? 1.0 : 0.0);
    }
  }
}

}  // namespace

Estimates estimate_parameters(const SpecimenSetup& setup, const FitResult& fit) {
  const std::size_t d = setup.free.size();
  const auto dd = static_cast<Eigen::Index>(d);
  Estimates out;
  const auto& best = fit.evaluations.at(fit.best);
  std::vector<double> unit = best.unit;
  out.objective_at_estimate = best.fitness;
  out.estimate_from = "best evaluated candidate";
  const auto q = fit_quadratic(fit, d);
  out.points = q.used.size();
  if (q.ok) {
    const Eigen::VectorXd minimum = -q.H.ldlt().solve(q.b);
    bool inside = true;
    for (Eigen::Index i = 0; i < dd; ++i) {
      double lo = 1.0, hi = 0.0;
      for (const auto k : q.used) {
        lo = std::min(lo, fit.evaluations[k].unit[static_cast<std::size_t>(i)]);
        hi = std::max(hi, fit.evaluations[k].unit[static_cast<std::size_t>(i)]);
      }
      inside = inside && minimum(i) >= lo && minimum(i) <= hi;
    }
    const double j_min = q.c + 0.5 * q.b.dot(minimum);  // the quadratic at its minimum
    if (inside) {
      for (Eigen::Index i = 0; i < dd; ++i) unit[static_cast<std::size_t>(i)] = minimum(i);
      out.estimate_from = "minimum of the quadratic";
      out.objective_at_estimate = j_min;
    }
    const double dof = static_cast<double>(best.misfit.terms) - static_cast<double>(d);
    out.scale = dof > 0.0 ? std::max(1.0, out.objective_at_estimate / dof) : 1.0;
    out.method = "local quadratic fit of the objective (covariance 2 H^-1";
    out.method += out.scale > 1.0 ? ", inflated by the misfit at the minimum)" : ")";
    out.interval = true;
    fill_intervals(out, setup, unit, 2.0 * out.scale * q.H.inverse());
    return out;
  }
  out.method =
      "search spread of the last generation (the quadratic fit was not positive definite: this is "
      "CMA-ES's search distribution, not a confidence interval)";
  fill_intervals(out, setup, unit, last_generation_covariance(fit, d));
  return out;
}

}  // namespace bondlab::specimen
