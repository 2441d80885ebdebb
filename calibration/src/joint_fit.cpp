#include "bondlab/calibration/joint_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

std::optional<double> JointFitResult::standard_error(std::size_t i) const {
  if (parameters[i].fixed || !identified[i]) return std::nullopt;
  return std::sqrt(std::max(cov(i, i), 0.0));
}

std::size_t JointFitResult::index(std::string_view name) const {
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (parameters[i].name == name) return i;
  }
  throw std::invalid_argument("no parameter '" + std::string(name) + "' in the fit");
}

namespace {

// What the fit works on: x = θ / scale, so that every unknown is O(1) (stiffnesses are 1e8 N/m,
// exponents 0.2) and one relative finite-difference step suits them all.
struct Scaling {
  std::vector<double> scale, lower, upper;  // per parameter, in x units
  std::vector<bool> free;
  std::vector<double> fixed_value;  // θ of fixed parameters, exactly (it may be inf: R_cb)
  std::vector<std::size_t> tie;     // index of the parameter a tied one follows, or size() if none
  std::vector<double> tie_factor;
  [[nodiscard]] std::vector<double> theta(const double* x) const {
    std::vector<double> t(scale.size());
    for (std::size_t j = 0; j < t.size(); ++j) t[j] = free[j] ? x[j] * scale[j] : fixed_value[j];
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (tie[j] < t.size()) t[j] = tie_factor[j] * t[tie[j]];
    }
    return t;
  }
};

struct TestSetup {
  const MeasuredTest* test = nullptr;
  std::vector<std::size_t> samples;  // the samples that enter the curve residuals
  bool peak = false;                 // peak feature used
  bool compression_peak = false;     // ... from crush_force
  double measured_peak = 0.0;
  double sigma = 1.0;       // noise of the curve samples [N]
  double peak_sigma = 1.0;  // standard error of the measured peak [N]
  double jump = 0.0;        // a finite-difference change larger than this is a branch switch [N]
  // Brittle tension and shear tests: the last sample before the measured drop (else npos). Samples
  // after it where the model still holds are caught between the two failures (a weaker specimen than
  // the law): they measure the strength mismatch, which the peak feature carries, and left in they
  // would pull the stiffness down — the law's elastic branch lies above the dropped measurement —
  // while the mirror case (a stronger specimen; the law already on its plateau) pulls on nothing.
  std::size_t measured_drop = std::numeric_limits<std::size_t>::max();
  // Huber loss by iteratively reweighted least squares: sqrt of min(1, c/|r|) per curve residual,
  // updated between solves. (A Ceres LossFunction acts on a whole residual block, here a whole
  // curve, so it cannot down-weight single samples.)
  std::vector<double> robust;
};

std::optional<double> model_peak(const LawModel& model, std::span<const double> theta,
                                 const TestSetup& setup) {
  return setup.compression_peak ? model.crush_force(theta, *setup.test)
                                : model.peak_force(theta, *setup.test);
}

class TestCost final : public ceres::CostFunction {
 public:
  TestCost(const LawModel& model, const Scaling& scaling, const TestSetup& setup, double curve_weight,
           double peak_weight)
      : model_(model),
        scaling_(scaling),
        setup_(setup),
        curve_weight_(curve_weight),
        peak_weight_(peak_weight) {
    set_num_residuals(static_cast<int>(setup.samples.size() + (setup.peak ? 1 : 0)));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(scaling.scale.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const auto theta = scaling_.theta(x);
    std::vector<double> forces;
    std::optional<double> peak;
    if (!simulate(theta, forces, peak)) return false;
    const std::size_t held_until = model_holds_until(forces);
    fill(forces, peak, residuals, held_until);
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    const std::size_t p = scaling_.scale.size();
    const std::size_t rows = static_cast<std::size_t>(num_residuals());
    double* J = jacobians[0];
    std::fill(J, J + rows * p, 0.0);
    std::vector<double> plus_r(rows), minus_r(rows);
    std::vector<double> plus_f, minus_f;
    std::optional<double> plus_peak, minus_peak;
    // Most tests depend on few parameters (a tension curve ignores k_s, m, n, ...). A parameter whose
    // step left every residual of this test bit-identical is skipped in the next evaluations; every
    // kFullEvery-th Jacobian is complete again, so a dependence that appears later is picked up.
    constexpr int kFullEvery = 6;
    const bool full = (evaluations_++ % kFullEvery) == 0;
    if (depends_.size() != p) depends_.assign(p, true);
    for (std::size_t j = 0; j < p; ++j) {
      if (!scaling_.free[j] || (!full && !depends_[j])) continue;
      // Forward difference (one simulation per parameter: the fit's cost is simulations), stepping
      // away from a bound that is within the step.
      const double h = 1e-6 * std::max(std::fabs(x[j]), 1.0);
      double hi = x[j] + h;
      double lo = x[j];
      if (hi > scaling_.upper[j]) {
        hi = x[j];
        lo = std::max(x[j] - h, scaling_.lower[j]);
      }
      if (!(hi > lo)) continue;
      auto t = theta;
      if (hi != x[j]) {
        t[j] = hi * scaling_.scale[j];
        if (!simulate(t, plus_f, plus_peak)) continue;
        minus_f = forces;
        minus_peak = peak;
      } else {
        t[j] = lo * scaling_.scale[j];
        if (!simulate(t, minus_f, minus_peak)) continue;
        plus_f = forces;
        plus_peak = peak;
      }
      const double dx = hi - lo;
      if (full) depends_[j] = plus_f != minus_f || plus_peak != minus_peak;
      for (std::size_t r = 0; r < setup_.samples.size(); ++r) {
        const std::size_t i = setup_.samples[r];
        if (caught_between(i, held_until)) continue;
        const double change = plus_f[i] - minus_f[i];
        // A jump means the sample switched branch (a failure moved past it): no gradient there.
        if (std::fabs(change) > setup_.jump) continue;
        J[r * p + j] = -change / dx * curve_weight_ * setup_.robust[r];
      }
      if (setup_.peak && plus_peak && minus_peak) {
        J[(rows - 1) * p + j] = -(*plus_peak - *minus_peak) / dx * peak_weight_;
      }
    }
    return true;
  }

 private:
  bool simulate(const std::vector<double>& theta, std::vector<double>& forces,
                std::optional<double>& peak) const {
    try {
      forces = model_.simulate(theta, *setup_.test);
      if (setup_.peak) peak = model_peak(model_, theta, setup_);
    } catch (const std::exception&) {
      return false;  // θ outside what the model accepts: Ceres rejects the step
    }
    for (const double f : forces) {
      if (!std::isfinite(f)) return false;
    }
    return forces.size() == setup_.test->size();
  }

  // The model holds (has not dropped below kDropShare of its running maximum) up to this sample.
  [[nodiscard]] std::size_t model_holds_until(const std::vector<double>& forces) const {
    constexpr double kDropShare = 0.75;
    if (setup_.measured_drop == std::numeric_limits<std::size_t>::max()) return 0;
    double running_max = 0.0;
    for (std::size_t i = 0; i < forces.size(); ++i) {
      if (running_max > 0.0 && forces[i] < kDropShare * running_max) return i;
      running_max = std::max(running_max, forces[i]);
    }
    return forces.size();
  }
  [[nodiscard]] bool caught_between(std::size_t i, std::size_t held_until) const {
    return i > setup_.measured_drop && i < held_until;
  }

  void fill(const std::vector<double>& forces, const std::optional<double>& peak, double* residuals,
            std::size_t held_until) const {
    for (std::size_t r = 0; r < setup_.samples.size(); ++r) {
      const std::size_t i = setup_.samples[r];
      residuals[r] = caught_between(i, held_until)
                         ? 0.0
                         : (setup_.test->curve.force[i] - forces[i]) * curve_weight_ * setup_.robust[r];
    }
    if (setup_.peak) {
      residuals[setup_.samples.size()] = peak ? (setup_.measured_peak - *peak) * peak_weight_ : 0.0;
    }
  }

  mutable int evaluations_ = 0;        // Ceres evaluates a cost function from one thread here
  mutable std::vector<bool> depends_;  // per parameter, from the last complete Jacobian
  const LawModel& model_;
  const Scaling& scaling_;
  const TestSetup& setup_;
  double curve_weight_;
  double peak_weight_;
};

Scaling make_scaling(const LawModel& model) {
  Scaling s;
  for (const auto& spec : model.parameters()) {
    double scale = std::fabs(spec.initial);
    if (!(scale > 0.0) || !std::isfinite(scale)) scale = 1.0;
    s.scale.push_back(scale);
    s.lower.push_back(spec.lower / scale);
    s.upper.push_back(spec.upper / scale);
    const bool tied = !spec.tied_to.empty();
    s.free.push_back(!spec.fixed && !tied && std::isfinite(spec.initial));
    s.fixed_value.push_back(spec.initial);
    s.tie.push_back(tied ? model.index(spec.tied_to) : model.size());
    s.tie_factor.push_back(spec.tie_factor);
  }
  return s;
}

struct Solved {
  ceres::Solver::Summary summary;
};

// Builds the problem for the given variance factors. `problem` owns the cost functions.
void build(ceres::Problem& problem, std::vector<double>& x, const LawModel& model, const Scaling& scaling,
           const std::vector<TestSetup>& setups, double curve_scale, double peak_scale,
           std::vector<TestCost*>* costs, const std::vector<bool>& extra_fixed) {
  for (const auto& setup : setups) {
    if (setup.samples.empty() && !setup.peak) {
      // A test the model does not respond to (make_setups): nothing to solve for.
      if (costs) costs->push_back(nullptr);
      continue;
    }
    auto* cost = new TestCost(model, scaling, setup, 1.0 / (setup.sigma * curve_scale),
                              1.0 / (setup.peak_sigma * peak_scale));
    if (costs) costs->push_back(cost);
    problem.AddResidualBlock(cost, nullptr, x.data());
  }
  const int p = static_cast<int>(x.size());
  std::vector<int> fixed;
  for (int j = 0; j < p; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    if (!scaling.free[ju] || extra_fixed[ju]) fixed.push_back(j);
  }
  if (static_cast<int>(fixed.size()) == p) {
    problem.SetParameterBlockConstant(x.data());
    return;
  }
  if (!fixed.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(p, fixed));
  for (int j = 0; j < p; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    if (std::isfinite(scaling.lower[ju])) problem.SetParameterLowerBound(x.data(), j, scaling.lower[ju]);
    if (std::isfinite(scaling.upper[ju])) problem.SetParameterUpperBound(x.data(), j, scaling.upper[ju]);
  }
}

// Which samples and features each test contributes: the curve samples (the peak samples left out
// where a peak feature stands for them), the peak feature where the model can fail on the path, and
// the weights.
std::vector<TestSetup> make_setups(const LawModel& model, const Dataset& dataset,
                                   const std::vector<AnalysedTest>& analysed, const JointFitOptions& options,
                                   const std::vector<double>& initial_theta) {
  std::vector<TestSetup> setups;
  setups.reserve(dataset.tests.size());
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const auto& a = analysed[t];
    TestSetup setup;
    setup.test = &test;
    setup.sigma = a.features.sigma;
    double force_scale = 0.0;
    for (const double f : test.curve.force) force_scale = std::max(force_scale, std::fabs(f));
    setup.jump = std::max(50.0 * a.features.noise, 1e-3 * std::max(force_scale, 1e-9));
    if (!model.responds_to(test)) {
      // No residual of this test depends on θ (a moment the law cannot produce): left out of the
      // solve and of the variance factors, whose pooled noise it would only inflate.
      setup.robust.clear();
      setups.push_back(std::move(setup));
      continue;
    }
    if (options.peak_features && a.features.has_peak) {
      setup.compression_peak = test.type() == cl::TestType::compression;
      TestSetup probe = setup;
      probe.peak = true;
      // Only where the model can fail on this path at all (a law with R_cb = inf never crushes).
      std::optional<double> initial_peak;
      try {
        initial_peak = model_peak(model, initial_theta, probe);
      } catch (const std::exception&) {
      }
      if (initial_peak) {
        setup.peak = true;
        setup.measured_peak = a.features.peak_force;
        if (test.type() != cl::TestType::compression && a.segments.brittle)
          setup.measured_drop = a.segments.peak_index;
        setup.peak_sigma = a.features.peak_stderr > 0.0 ? a.features.peak_stderr : setup.sigma;
      }
    }
    for (std::size_t i = 0; i < test.size(); ++i) {
      if (setup.peak && a.segments.peak.contains(i)) continue;
      setup.samples.push_back(i);
    }
    setup.robust.assign(setup.samples.size(), 1.0);
    setups.push_back(std::move(setup));
  }

  return setups;
}

// Bounds: a free parameter that ends on one is not identified by these data; nor is one whose
// Jacobian column vanished (extra_fixed).
void flag_bounds(JointFitResult& result, const Scaling& scaling, const std::vector<double>& x,
                 const std::vector<bool>& extra_fixed) {
  const std::size_t p = x.size();
  result.at_bound.assign(p, false);
  result.identified.assign(p, false);
  for (std::size_t j = 0; j < p; ++j) {
    if (!scaling.free[j]) continue;
    const double tolerance = 1e-6 * std::max(1.0, std::fabs(x[j]));
    result.at_bound[j] =
        std::fabs(x[j] - scaling.lower[j]) <= tolerance || std::fabs(x[j] - scaling.upper[j]) <= tolerance;
    result.identified[j] = !result.at_bound[j] && !extra_fixed[j];
    if (extra_fixed[j] && result.parameters[j].note.empty()) {
      result.parameters[j].note =
          "not identified: the data carry no information on it; kept at its start value";
    }
  }
  for (std::size_t j = 0; j < p; ++j) {
    if (result.at_bound[j]) result.parameters[j].note = "at a bound: not identified by these data";
  }
}

// Covariance (ceres::Covariance) of the final weighted problem, with at-bound and unidentified
// parameters held: their standard errors are not reported.
void ceres_covariance(JointFitResult& result, std::vector<double>& x, const LawModel& model,
                      const Scaling& scaling, const std::vector<TestSetup>& setups, double curve_scale,
                      double peak_scale, const JointFitOptions& options) {
  const std::size_t p = x.size();
  result.covariance.assign(p * p, 0.0);
  if (options.covariance) {
    std::vector<bool> held(p, false);
    for (std::size_t j = 0; j < p; ++j) held[j] = !result.identified[j];
    ceres::Problem problem;
    build(problem, x, model, scaling, setups, curve_scale, peak_scale, nullptr, held);
    bool any_free = false;
    for (std::size_t j = 0; j < p; ++j) any_free = any_free || (scaling.free[j] && !held[j]);
    if (any_free) {
      ceres::Covariance::Options covariance_options;
      covariance_options.algorithm_type = ceres::DENSE_SVD;
      covariance_options.null_space_rank = -1;
      covariance_options.min_reciprocal_condition_number = 1e-14;
      covariance_options.num_threads = 1;
      ceres::Covariance covariance(covariance_options);
      const std::vector<std::pair<const double*, const double*>> blocks{{x.data(), x.data()}};
      std::vector<double> c(p * p, 0.0);
      if (covariance.Compute(blocks, &problem) &&
          covariance.GetCovarianceBlock(x.data(), x.data(), c.data())) {
        for (std::size_t a = 0; a < p; ++a) {
          for (std::size_t b = 0; b < p; ++b) {
            result.covariance[a * p + b] = c[a * p + b] * scaling.scale[a] * scaling.scale[b];
          }
        }
      } else {
        result.message += "; covariance could not be computed";
        std::fill(result.identified.begin(), result.identified.end(), false);
      }
    }
  }
}

// Test-clustered (sandwich) covariance: the samples of one curve are not independent when the
// specimens differ (a stiffer rod shifts all its samples the same way), so the covariance above,
// which counts every sample as information, is too narrow for the stiffnesses. The sandwich
// A⁻¹ (Σ_tests g_t g_tᵀ) A⁻¹ · T/(T−1), g_t = J_tᵀ r_t, treats tests as the independent units.
// Each standard error is the larger of the two; the correlations stay those of ceres::Covariance.
void inflate_by_clusters(JointFitResult& result, std::vector<double>& x, const LawModel& model,
                         const Scaling& scaling, const std::vector<TestSetup>& setups, double curve_scale,
                         double peak_scale, const JointFitOptions& options) {
  const std::size_t p = x.size();
  result.sandwich_standard_error.assign(p, 0.0);
  result.informing_tests.assign(p, 0);
  if (options.covariance && setups.size() >= 2) {
    std::vector<std::size_t> columns;
    for (std::size_t j = 0; j < p; ++j) {
      if (result.identified[j]) columns.push_back(j);
    }
    const auto q = static_cast<Eigen::Index>(columns.size());
    if (q > 0) {
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(q, q);
      Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(q, q);
      std::size_t clusters_used = 0;
      for (const auto& setup : setups) {
        if (setup.samples.empty() && !setup.peak) continue;
        ++clusters_used;
        const TestCost cost(model, scaling, setup, 1.0 / (setup.sigma * curve_scale),
                            1.0 / (setup.peak_sigma * peak_scale));
        const auto rows = static_cast<std::size_t>(cost.num_residuals());
        std::vector<double> r(rows), Jt(rows * p);
        const double* parameters[] = {x.data()};
        double* jac[] = {Jt.data()};
        if (!cost.Evaluate(parameters, r.data(), jac)) continue;
        Eigen::MatrixXd J(static_cast<Eigen::Index>(rows), q);
        Eigen::VectorXd rv(static_cast<Eigen::Index>(rows));
        for (std::size_t k = 0; k < rows; ++k) {
          rv(static_cast<Eigen::Index>(k)) = r[k];
          for (Eigen::Index c = 0; c < q; ++c)
            J(static_cast<Eigen::Index>(k), c) = Jt[k * p + columns[static_cast<std::size_t>(c)]];
        }
        for (Eigen::Index c = 0; c < q; ++c) {
          if (J.col(c).norm() > 0.0) ++result.informing_tests[columns[static_cast<std::size_t>(c)]];
        }
        A += J.transpose() * J;
        const Eigen::VectorXd g = J.transpose() * rv;
        meat += g * g.transpose();
      }
      const double clusters = static_cast<double>(std::max<std::size_t>(clusters_used, 2));
      meat *= clusters / (clusters - 1.0);
      const Eigen::MatrixXd bread =
          Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(A).pseudoInverse();
      const Eigen::MatrixXd sandwich = bread * meat * bread;
      std::vector<double> inflate(p, 1.0);
      for (Eigen::Index c = 0; c < q; ++c) {
        const std::size_t j = columns[static_cast<std::size_t>(c)];
        const double se = std::sqrt(std::max(sandwich(c, c), 0.0)) * scaling.scale[j];
        result.sandwich_standard_error[j] = se;
        const double wald = std::sqrt(std::max(result.covariance[j * p + j], 0.0));
        if (wald > 0.0 && se > wald) inflate[j] = se / wald;
      }
      for (std::size_t a = 0; a < p; ++a) {
        for (std::size_t b = 0; b < p; ++b) result.covariance[a * p + b] *= inflate[a] * inflate[b];
      }
    }
  }
}

// A tied parameter (R_s0 = 1.66 R_tb) carries the uncertainty of the one it follows, scaled.
void propagate_ties(JointFitResult& result, const Scaling& scaling) {
  const std::size_t p = scaling.scale.size();
  for (std::size_t j = 0; j < p; ++j) {
    const std::size_t o = scaling.tie[j];
    if (o >= p) continue;
    const double f = scaling.tie_factor[j];
    result.identified[j] = result.identified[o];
    if (j < result.informing_tests.size()) result.informing_tests[j] = result.informing_tests[o];
    for (std::size_t b = 0; b < p; ++b) {
      result.covariance[j * p + b] = f * result.covariance[o * p + b];
      result.covariance[b * p + j] = f * result.covariance[b * p + o];
    }
    result.covariance[j * p + j] = f * f * result.covariance[o * p + o];
    if (result.parameters[j].note.empty())
      result.parameters[j].note =
          fmt::format("tied: {} = {:g} {}", result.parameters[j].name, f, result.parameters[o].name);
  }
}

// Residuals per test and sample (all samples, peak samples included), RMSE, likelihood, AIC, BIC.
void collect_residuals(JointFitResult& result, const LawModel& model, const Scaling& scaling,
                       const std::vector<TestSetup>& setups) {
  const std::size_t p = scaling.scale.size();
  double ss_all = 0.0;
  double weighted_ss = 0.0;
  double log_sigma = 0.0;
  for (std::size_t t = 0; t < setups.size(); ++t) {
    const auto& setup = setups[t];
    const auto& test = *setup.test;
    TestFit fit;
    fit.test_id = test.id();
    fit.sigma = setup.sigma;
    try {
      fit.model = model.simulate(result.values, test);
    } catch (const std::exception&) {
      fit.model.assign(test.size(), 0.0);
    }
    double ss = 0.0;
    fit.residual.resize(test.size());
    for (std::size_t i = 0; i < test.size(); ++i) {
      fit.residual[i] = test.curve.force[i] - fit.model[i];
      ss += fit.residual[i] * fit.residual[i];
      weighted_ss += fit.residual[i] * fit.residual[i] / (setup.sigma * setup.sigma);
      log_sigma += std::log(setup.sigma);
    }
    fit.rmse = std::sqrt(ss / static_cast<double>(test.size()));
    ss_all += ss;
    result.sample_count += test.size();
    if (setup.peak) {
      fit.peak_feature = true;
      fit.measured_peak = setup.measured_peak;
      try {
        fit.model_peak = model_peak(model, result.values, setup).value_or(0.0);
      } catch (const std::exception&) {
      }
      ++result.peak_count;
    }
    result.tests.push_back(std::move(fit));
  }
  const auto n = static_cast<double>(result.sample_count);
  result.rmse = n > 0 ? std::sqrt(ss_all / n) : 0.0;
  for (std::size_t j = 0; j < p; ++j) result.free_count += scaling.free[j] ? 1 : 0;
  const double s2 = std::max(weighted_ss / std::max(n, 1.0), 1e-300);
  result.log_likelihood = -0.5 * n * (std::log(2.0 * std::numbers::pi * s2) + 1.0) - log_sigma;
  const double k = static_cast<double>(result.free_count) + 1.0;
  result.aic = 2.0 * k - 2.0 * result.log_likelihood;
  result.bic = k * std::log(std::max(n, 1.0)) - 2.0 * result.log_likelihood;
}

// The starting point in scaled coordinates: each parameter's initial value (0 where it has none),
// clamped to its bounds.
std::vector<double> initial_point(const LawModel& model, const Scaling& scaling) {
  const std::size_t p = model.size();
  std::vector<double> x(p);
  for (std::size_t j = 0; j < p; ++j) {
    const double v = std::isfinite(model.parameters()[j].initial) ? model.parameters()[j].initial : 0.0;
    x[j] = std::clamp(v / scaling.scale[j], scaling.lower[j], scaling.upper[j]);
  }
  return x;
}

// Weights given by the caller (a bootstrap replicate): the variance factors and each sample's
// robust weight.
void apply_given_weights(std::vector<TestSetup>& setups, const JointFitOptions& options, double& curve_scale,
                         double& peak_scale) {
  if (!options.weights) return;
  curve_scale = options.weights->curve_scale;
  peak_scale = options.weights->peak_scale;
  for (std::size_t t = 0; t < setups.size() && t < options.weights->robust.size(); ++t) {
    const auto& robust = options.weights->robust[t];
    if (robust.size() != setups[t].test->size()) continue;
    for (std::size_t r = 0; r < setups[t].samples.size(); ++r)
      setups[t].robust[r] = robust[setups[t].samples[r]];
  }
}

ceres::Solver::Options solver_options(const JointFitOptions& options) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = 1e-9;
  solver.gradient_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-8;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  return solver;
}

// Every residual row of a solved problem in σ-units (the variance factors taken out again), which
// rows are peaks, and the Jacobian rows (row-major, p columns, whitened with the current factors).
struct WhitenedRows {
  std::vector<double> residual;
  std::vector<bool> is_peak;
  std::vector<double> jacobian;
};

WhitenedRows whitened_rows(const std::vector<TestCost*>& costs, const std::vector<TestSetup>& setups,
                           const std::vector<double>& x, double curve_scale, double peak_scale) {
  const std::size_t p = x.size();
  WhitenedRows rows_out;
  for (std::size_t t = 0; t < setups.size(); ++t) {
    if (costs[t] == nullptr) continue;
    const auto rows = static_cast<std::size_t>(costs[t]->num_residuals());
    std::vector<double> r(rows), J(rows * p);
    const double* parameters[] = {x.data()};
    double* jac[] = {J.data()};
    if (!costs[t]->Evaluate(parameters, r.data(), jac)) {
      // Cannot happen at an accepted point; zeros keep the rows aligned with the setups.
      std::fill(r.begin(), r.end(), 0.0);
      std::fill(J.begin(), J.end(), 0.0);
    }
    for (std::size_t k = 0; k < rows; ++k) {
      const bool peak_row = setups[t].peak && k + 1 == rows;
      rows_out.residual.push_back(r[k] * (peak_row ? peak_scale : curve_scale));
      rows_out.is_peak.push_back(peak_row);
      rows_out.jacobian.insert(rows_out.jacobian.end(), J.begin() + static_cast<std::ptrdiff_t>(k * p),
                               J.begin() + static_cast<std::ptrdiff_t>((k + 1) * p));
    }
  }
  return rows_out;
}

// The Jacobian's columns of the parameters still free.
Eigen::MatrixXd free_jacobian(const WhitenedRows& rows, const std::vector<std::size_t>& free_columns,
                              std::size_t p) {
  const auto n_rows = rows.residual.size();
  Eigen::MatrixXd J(static_cast<Eigen::Index>(n_rows), static_cast<Eigen::Index>(free_columns.size()));
  for (std::size_t k = 0; k < n_rows; ++k) {
    for (std::size_t c = 0; c < free_columns.size(); ++c) {
      J(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(c)) = rows.jacobian[k * p + free_columns[c]];
    }
  }
  return J;
}

// Parameters the data do not constrain at all (a zero Jacobian column, e.g. R_cb without visible
// crushing) are held where they are and flagged; the others keep the normal matrix regular. True
// when any was newly held.
bool hold_unconstrained(const Eigen::MatrixXd& J, const std::vector<std::size_t>& free_columns,
                        std::vector<bool>& extra_fixed) {
  const double largest = J.size() > 0 ? J.colwise().norm().maxCoeff() : 0.0;
  bool refix = false;
  for (std::size_t c = 0; c < free_columns.size(); ++c) {
    const double norm = J.col(static_cast<Eigen::Index>(c)).norm();
    if (!(norm > 1e-12 * largest) || norm == 0.0) {
      extra_fixed[free_columns[c]] = true;
      refix = true;
    }
  }
  return refix;
}

// The leverage of each row: the diagonal of the hat matrix J (JᵀJ)⁺ Jᵀ.
Eigen::VectorXd leverages(const Eigen::MatrixXd& J) {
  Eigen::VectorXd leverage = Eigen::VectorXd::Zero(J.rows());
  if (J.cols() > 0) {
    const Eigen::MatrixXd normal = J.transpose() * J;
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> inverse(normal);
    const Eigen::MatrixXd projected = J * inverse.pseudoInverse();
    leverage = (projected.array() * J.array()).rowwise().sum();
  }
  return leverage;
}

// Variance factors from the whitened residuals, leverage-corrected.
void estimate_variance_factors(const WhitenedRows& rows, const Eigen::VectorXd& leverage,
                               const JointFitOptions& options, double& curve_scale, double& peak_scale) {
  double ss_curve = 0, ss_peak = 0, dof_curve = 0, dof_peak = 0;
  const double clip =
      options.huber > 0.0 ? options.huber * curve_scale : std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < rows.residual.size(); ++k) {
    const double r = rows.residual[k];
    const double h = leverage(static_cast<Eigen::Index>(k));
    if (rows.is_peak[k]) {
      ss_peak += r * r;
      dof_peak += 1.0 - h;
    } else {
      ss_curve += std::min(r * r, clip * clip);  // winsorised: a switched sample is not noise
      dof_curve += 1.0 - h;
    }
  }
  if (dof_curve > 0.5) curve_scale = std::sqrt(std::max(ss_curve / dof_curve, 1e-12));
  // With few peaks the factor is poorly determined; it is never taken below 1 (the peak's own noise).
  if (dof_peak > 0.5) peak_scale = std::max(1.0, std::sqrt(ss_peak / dof_peak));
}

// Huber weights for the next solve, from the current residuals and the clip c.
void update_robust_weights(std::vector<TestSetup>& setups, const WhitenedRows& rows, double c) {
  std::size_t k = 0;
  for (std::size_t t = 0; t < setups.size(); ++t) {
    auto& setup = setups[t];
    for (std::size_t r = 0; r < setup.samples.size(); ++r, ++k) {
      // residual holds the current weighted residual; undo the previous robust weight.
      const double raw = std::fabs(rows.residual[k]) / std::max(setup.robust[r], 1e-300);
      setup.robust[r] = raw > c ? std::sqrt(c / raw) : 1.0;
    }
    if (setup.peak) ++k;
  }
}

// The weights of the last solve (the robust weights are updated only between solves, so the setups
// hold the last solve's), per sample of each test.
void record_weights(JointFitResult& result, const std::vector<TestSetup>& setups, double solved_curve_scale,
                    double solved_peak_scale) {
  result.weights.curve_scale = solved_curve_scale;
  result.weights.peak_scale = solved_peak_scale;
  for (const auto& setup : setups) {
    std::vector<double> robust(setup.test->size(), 1.0);
    for (std::size_t r = 0; r < setup.samples.size(); ++r) robust[setup.samples[r]] = setup.robust[r];
    result.weights.robust.push_back(std::move(robust));
  }
}

}  // namespace

JointFitResult fit_joint(const LawModel& model, const Dataset& dataset,
                         const std::vector<AnalysedTest>& analysed, const JointFitOptions& options) {
  if (analysed.size() != dataset.tests.size())
    throw std::invalid_argument("fit_joint: analysed tests do not match the dataset");
  JointFitResult result;
  result.parameters = model.parameters();
  const std::size_t p = model.size();
  const Scaling scaling = make_scaling(model);
  std::vector<double> x = initial_point(model, scaling);

  auto setups = make_setups(model, dataset, analysed, options, scaling.theta(x.data()));

  std::vector<bool> extra_fixed(p, false);
  double curve_scale = 1.0;
  double peak_scale = 1.0;
  apply_given_weights(setups, options, curve_scale, peak_scale);
  double solved_curve_scale = curve_scale;
  double solved_peak_scale = peak_scale;
  ceres::Solver::Summary summary;
  const ceres::Solver::Options solver = solver_options(options);
  const int rounds = std::max(1, options.variance_rounds + 1);
  for (int round = 0; round < rounds; ++round) {
    ceres::Problem::Options problem_options;
    ceres::Problem problem(problem_options);
    std::vector<TestCost*> costs;
    build(problem, x, model, scaling, setups, curve_scale, peak_scale, &costs, extra_fixed);
    ceres::Solve(solver, &problem, &summary);
    solved_curve_scale = curve_scale;
    solved_peak_scale = peak_scale;
    result.iterations += static_cast<int>(summary.iterations.size());
    // A solve with given weights, held (no further round) and no covariance wanted — a bootstrap
    // replicate — needs nothing of the re-estimation below; it keeps the weights it was given.
    if (options.weights && !options.covariance && round + 1 == rounds) break;

    // Variance factors from the whitened residuals (σ-units, without the factors), leverage-corrected.
    const WhitenedRows rows = whitened_rows(costs, setups, x, curve_scale, peak_scale);
    std::vector<std::size_t> free_columns;
    for (std::size_t j = 0; j < p; ++j) {
      if (scaling.free[j] && !extra_fixed[j]) free_columns.push_back(j);
    }
    const Eigen::MatrixXd J = free_jacobian(rows, free_columns, p);
    if (hold_unconstrained(J, free_columns, extra_fixed)) {
      --round;  // redo this round without them (it happens at most once per parameter)
      continue;
    }
    estimate_variance_factors(rows, leverages(J), options, curve_scale, peak_scale);
    if (options.huber > 0.0 && round + 1 < rounds)
      update_robust_weights(setups, rows, options.huber * curve_scale);
  }
  result.curve_scale = curve_scale;
  result.peak_scale = peak_scale;
  record_weights(result, setups, solved_curve_scale, solved_peak_scale);
  result.converged = summary.IsSolutionUsable();
  result.message = summary.message;
  result.values = scaling.theta(x.data());

  flag_bounds(result, scaling, x, extra_fixed);
  ceres_covariance(result, x, model, scaling, setups, curve_scale, peak_scale, options);
  inflate_by_clusters(result, x, model, scaling, setups, curve_scale, peak_scale, options);
  propagate_ties(result, scaling);
  collect_residuals(result, model, scaling, setups);
  return result;
}

}  // namespace bondlab::calibration
