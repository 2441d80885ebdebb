#include "bondlab/calibration/effect_search.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {
// The search's settings, in one place: each changes which effects are found and how fast, and the
// diagnosis tests (tests/diagnosis) were tuned with these values.

// A model's failure: the first sample below this share of the running maximum force.
constexpr double kModelDropShare = 0.75;
// A model failing within this many samples (or this share of the curve) of the measured peak
// misses it by specimen scatter; farther away it is simply wrong there.
constexpr std::size_t kSwitchGapMinimumSamples = 3;
constexpr std::size_t kSwitchGapCurveDivisor = 20;
// The scan of an effect parameter with a non-negative range starts this many times below its
// typical value, and takes this many points per axis (one parameter: a finer single axis).
constexpr double kScanBelowTypical = 30.0;
constexpr int kScanPointsSingleAxis = 24;
constexpr int kScanPointsPerAxis = 9;
// Compass search: first step as a share of each parameter's scale, growth after a success (at most
// kCompassExpansions in a row), shrink after a failure; the first kCompassSweepsAlwaysRun sweeps
// run whether or not they improve.
constexpr double kCompassFirstStep = 0.2;
constexpr int kCompassExpansions = 4;
constexpr double kCompassGrow = 2.0;
constexpr double kCompassShrink = 0.4;
constexpr int kCompassSweepsAlwaysRun = 3;
constexpr int kCompassPolishSweeps = 4;
// Nelder–Mead: the scale of an effect parameter at zero (a share of its range), the first simplex's
// steps (a share of a base parameter; in scaled units for the newest effect's), the relative spread
// at which it stops, and its budget of evaluations.
constexpr double kSimplexScaleShareOfRange = 0.01;
constexpr double kSimplexBaseStep = 0.1;
constexpr double kSimplexEffectStep = 0.5;
constexpr double kSimplexTolerance = 1e-10;
constexpr int kSimplexEvaluations = 1500;
// Least-squares iterations of the polish of every effect but the last (the last gets the caller's).
constexpr int kIntermediatePolishIterations = 60;
}  // namespace

// Samples caught between two branches: in a test that fails (tension, shear), those between the
// measured peak and the model's — where one curve has already dropped and the other has not. Their
// misfit is the strength mismatch of that specimen (specimen scatter moves the measured peak), which
// the peak features already carry; counted as curve misfit they dwarf everything else and reward any
// effect that blurs the drop. They are left out of every comparison of curves.
std::pair<std::size_t, std::size_t> switch_gap(const AnalysedTest& a, const std::vector<double>& model,
                                               contactlaw::TestType type) {
  if (type == cl::TestType::compression || !a.segments.has_peak || !a.segments.brittle || model.empty())
    return {0, 0};
  // The model's drop: the first sample that falls below kModelDropShare of the force before it.
  std::size_t model_peak = model.size();
  double running_max = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (i > 0 && running_max > 0.0 && model[i] < kModelDropShare * running_max &&
        model[i - 1] >= kModelDropShare * running_max) {
      model_peak = i - 1;
      break;
    }
    running_max = std::max(running_max, model[i]);
  }
  if (model_peak == model.size()) return {0, 0};  // the model does not drop on this path
  const std::size_t measured_peak = a.segments.peak_index;
  const std::size_t begin = std::min(model_peak, measured_peak) + 1;
  const std::size_t end = std::max(model_peak, measured_peak) + 1;
  // Specimen scatter moves a peak by a few per cent; a model failing far from the measured peak is
  // simply wrong there, and that misfit must count.
  if (end - begin > std::max(kSwitchGapMinimumSamples, model.size() / kSwitchGapCurveDivisor)) return {0, 0};
  return {begin, end};  // [begin, end)
}

std::vector<double> sigmas_of(const JointFitResult& fit) {
  std::vector<double> s;
  s.reserve(fit.tests.size());
  for (const auto& t : fit.tests) s.push_back(t.sigma > 0.0 ? t.sigma : 1.0);
  return s;
}

// Base-parameter specs for extended fits: start at the current fit's values, keep held ones held.
std::vector<ParameterSpec> base_specs_from(const JointFitResult& fit) {
  std::vector<ParameterSpec> specs(
      fit.parameters.begin(),
      fit.parameters.begin() + static_cast<std::ptrdiff_t>(cl::kParameterNames.size()));
  for (std::size_t i = 0; i < specs.size(); ++i)
    specs[i].initial = std::clamp(fit.values[i], specs[i].lower, specs[i].upper);
  return specs;
}

// Weighted sum of squared residuals of a model over the whole dataset, Σ ((measured − model)/σ_t)².
// (switch_gap samples left out).
double weighted_sse(const LawModel& model, std::span<const double> theta, const Dataset& dataset,
                    const std::vector<AnalysedTest>& analysed, const std::vector<double>& sigma) {
  double sse = 0.0;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const auto forces = model.simulate(theta, test);
    const auto [gap_begin, gap_end] = switch_gap(analysed[t], forces, test.type());
    for (std::size_t i = 0; i < forces.size(); ++i) {
      if (i >= gap_begin && i < gap_end) continue;
      const double z = (test.curve.force[i] - forces[i]) / sigma[t];
      sse += z * z;
    }
    // The peak itself, as the joint fit's peak feature: the samples left out around it must not
    // let a search move the model's failure away from the measured one.
    if (test.type() != cl::TestType::compression && analysed[t].segments.has_peak && !forces.empty()) {
      const double z =
          (analysed[t].features.peak_force - *std::max_element(forces.begin(), forces.end())) / sigma[t];
      sse += z * z;
    }
  }
  return sse;
}

namespace {

// Values to scan for one effect parameter: its zero, its typical value and a spread over its range
// (logarithmic for non-negative ranges, whose scale is unknown a priori).
std::vector<double> scan_values(const cl::EffectParameter& p, int count) {
  std::vector<double> values{p.zero, p.typical};
  if (p.lower >= 0.0) {
    const double lo = std::max(p.lower, std::max(std::fabs(p.typical), 1e-300) / kScanBelowTypical);
    for (int i = 0; i < count; ++i)
      values.push_back(lo * std::pow(p.upper / lo, static_cast<double>(i) / (count - 1)));
  } else {
    for (int i = 0; i < count; ++i) values.push_back(p.lower + (p.upper - p.lower) * i / (count - 1));
  }
  for (double& v : values) v = std::clamp(v, p.lower, p.upper);  // pow() may overshoot by an ulp
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

}  // namespace

// Start values for the newest effect of `model`: a scan of its parameters with everything else held.
// Brittle switches and thresholds make the objective piecewise smooth in an effect's parameters (a
// softening length, a slack), so a gradient method started at one guess stalls; the scan finds the
// basin, the joint fit then refines it.
std::vector<double> scanned_start(const ExtendedLawModel& model, const Dataset& dataset,
                                  const std::vector<AnalysedTest>& analysed,
                                  const std::vector<double>& sigma) {
  auto theta = model.initial_values();
  const auto* effect = model.effects().back();
  const auto parameters = effect->parameters();
  const std::size_t offset = theta.size() - parameters.size();
  std::vector<std::vector<double>> axes;
  for (const auto& p : parameters)
    axes.push_back(scan_values(p, parameters.size() == 1 ? kScanPointsSingleAxis : kScanPointsPerAxis));
  std::vector<std::size_t> index(parameters.size(), 0);
  auto best = theta;
  double best_sse = std::numeric_limits<double>::infinity();
  while (true) {
    for (std::size_t j = 0; j < parameters.size(); ++j) theta[offset + j] = axes[j][index[j]];
    const double sse = weighted_sse(model, theta, dataset, analysed, sigma);
    if (sse < best_sse) {
      best_sse = sse;
      best = theta;
    }
    std::size_t j = 0;
    while (j < index.size() && ++index[j] == axes[j].size()) index[j++] = 0;
    if (j == index.size()) break;
  }
  return best;
}

// Derivative-free refinement of every free parameter (a compass search on the weighted misfit):
// brittle switches make the misfit jump wherever a failure moves past a sample, which stalls a
// gradient method's trust region long before the optimum; a compass search steps over the jumps.
// The joint fit then polishes from here.
std::vector<double> compass_search(const ExtendedLawModel& model, std::vector<double> theta,
                                   const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                   const std::vector<double>& sigma, int sweeps) {
  const auto& specs = model.parameters();
  std::vector<double> step(theta.size(), 0.0);
  for (std::size_t j = 0; j < theta.size(); ++j) {
    if (specs[j].fixed) continue;
    double scale = std::fabs(theta[j]);
    if (j >= cl::kParameterNames.size() && !model.effects().empty()) {
      // An effect parameter: its typical value sets the scale when it sits at zero.
      const auto newest = model.effects().back()->parameters();
      if (j >= theta.size() - newest.size()) {
        scale = std::max(scale, std::fabs(newest[j - (theta.size() - newest.size())].typical));
      }
    }
    step[j] = kCompassFirstStep * (scale > 0.0 ? scale : 1.0);
  }
  double best = weighted_sse(model, theta, dataset, analysed, sigma);
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    bool improved = false;
    for (std::size_t j = 0; j < theta.size(); ++j) {
      if (step[j] == 0.0) continue;
      bool moved = false;
      for (const double direction : {1.0, -1.0}) {
        for (int expand = 0; expand < kCompassExpansions; ++expand) {
          auto trial = theta;
          trial[j] = std::clamp(theta[j] + direction * step[j], specs[j].lower, specs[j].upper);
          if (trial[j] == theta[j]) break;
          double sse = std::numeric_limits<double>::infinity();
          try {
            sse = weighted_sse(model, trial, dataset, analysed, sigma);
          } catch (const std::exception&) {
          }
          if (!(sse < best)) break;
          best = sse;
          theta = std::move(trial);
          moved = true;
          step[j] *= kCompassGrow;
        }
        if (moved) break;
      }
      if (!moved) step[j] *= kCompassShrink;
      improved = improved || moved;
    }
    if (!improved && sweep >= kCompassSweepsAlwaysRun) break;
  }
  return theta;
}

namespace {

// The free parameters of a simplex search and the magnitude each is scaled by; `newest`: the index
// of the newest effect's first parameter.
struct SimplexCoordinates {
  std::vector<std::size_t> free;
  std::vector<double> scale;
  std::size_t newest = 0;
};

SimplexCoordinates simplex_coordinates(const ExtendedLawModel& model, const std::vector<double>& theta) {
  const auto& specs = model.parameters();
  SimplexCoordinates c;
  c.newest =
      model.effects().empty() ? theta.size() : theta.size() - model.effects().back()->parameters().size();
  for (std::size_t j = 0; j < theta.size(); ++j) {
    if (specs[j].fixed) continue;
    double s = std::fabs(theta[j]);
    if (j >= c.newest) s = std::max(s, std::fabs(model.effects().back()->parameters()[j - c.newest].typical));
    if (j >= cl::kParameterNames.size() && s == 0.0)
      s = std::max(std::fabs(specs[j].upper - specs[j].lower) * kSimplexScaleShareOfRange, 1e-12);
    c.free.push_back(j);
    c.scale.push_back(s > 0.0 ? s : 1.0);
  }
  return c;
}

// The start vertex (theta, scaled) and one vertex displaced along each free coordinate.
std::vector<std::vector<double>> initial_simplex(const SimplexCoordinates& c,
                                                 const std::vector<double>& theta) {
  const std::size_t n = c.free.size();
  std::vector<std::vector<double>> simplex(n + 1, std::vector<double>(n));
  for (std::size_t k = 0; k < n; ++k) simplex[0][k] = theta[c.free[k]] / c.scale[k];
  for (std::size_t i = 1; i <= n; ++i) {
    simplex[i] = simplex[0];
    // Base parameters: kSimplexBaseStep of their value. The newest effect's: kSimplexEffectStep of its
    // typical value, whatever it starts at, so that the simplex explores the effect's scale at once.
    const bool effect_parameter = c.free[i - 1] >= c.newest;
    simplex[i][i - 1] += effect_parameter
                             ? kSimplexEffectStep
                             : (simplex[0][i - 1] != 0.0 ? kSimplexBaseStep * std::fabs(simplex[0][i - 1])
                                                         : kSimplexEffectStep);
  }
  return simplex;
}

// One iteration of Nelder–Mead (reflect, expand, contract or shrink) with the adaptive
// coefficients; false when the simplex has converged (and nothing was evaluated).
template <class Misfit>
bool nelder_mead_iteration(std::vector<std::vector<double>>& simplex, std::vector<double>& value, Misfit& f) {
  const std::size_t n = simplex.size() - 1;
  const double dn = static_cast<double>(n);
  const double alpha = 1.0, beta = 1.0 + 2.0 / dn, gamma = 0.75 - 1.0 / (2.0 * dn), delta = 1.0 - 1.0 / dn;
  std::vector<std::size_t> order(n + 1);
  for (std::size_t i = 0; i <= n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return value[a] < value[b]; });
  const std::size_t best = order.front(), worst = order.back(), second = order[n - 1];
  if (value[worst] - value[best] <= kSimplexTolerance * std::fabs(value[best])) return false;
  std::vector<double> centroid(n, 0.0);
  for (std::size_t i = 0; i <= n; ++i) {
    if (i == worst) continue;
    for (std::size_t k = 0; k < n; ++k) centroid[k] += simplex[i][k] / dn;
  }
  auto along = [&](double t) {
    std::vector<double> y(n);
    for (std::size_t k = 0; k < n; ++k) y[k] = centroid[k] + t * (simplex[worst][k] - centroid[k]);
    return y;
  };
  const auto reflected = along(-alpha);
  const double fr = f(reflected);
  if (fr < value[best]) {
    const auto expanded = along(-alpha * beta);
    const double fe = f(expanded);
    if (fe < fr) {
      simplex[worst] = expanded, value[worst] = fe;
    } else {
      simplex[worst] = reflected, value[worst] = fr;
    }
  } else if (fr < value[second]) {
    simplex[worst] = reflected, value[worst] = fr;
  } else {
    const bool outside = fr < value[worst];
    const auto contracted = along(outside ? -alpha * gamma : gamma);
    const double fc = f(contracted);
    if (fc < std::min(fr, value[worst])) {
      simplex[worst] = contracted, value[worst] = fc;
    } else {
      for (std::size_t i = 0; i <= n; ++i) {
        if (i == best) continue;
        for (std::size_t k = 0; k < n; ++k)
          simplex[i][k] = simplex[best][k] + delta * (simplex[i][k] - simplex[best][k]);
        value[i] = f(simplex[i]);
      }
    }
  }
  return true;
}

}  // namespace

// Nelder–Mead on the free parameters, in coordinates scaled by each parameter's magnitude (the
// adaptive coefficients of Gao & Han 2012 for a dozen dimensions). Derivative-free, so it steps over
// the misfit's jumps where a failure moves past a sample, and as a simplex it follows the valleys
// along which an effect trades off against base parameters — which a coordinate search cannot.
std::vector<double> simplex_search(const ExtendedLawModel& model, std::vector<double> theta,
                                   const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                   const std::vector<double>& sigma, int max_evaluations) {
  const auto& specs = model.parameters();
  const SimplexCoordinates coordinates = simplex_coordinates(model, theta);
  const auto& free = coordinates.free;
  const auto& scale = coordinates.scale;
  const std::size_t n = free.size();
  if (n == 0) return theta;
  auto to_theta = [&](const std::vector<double>& y) {
    auto t = theta;
    for (std::size_t k = 0; k < n; ++k) {
      t[free[k]] = std::clamp(y[k] * scale[k], specs[free[k]].lower, specs[free[k]].upper);
    }
    return t;
  };
  int evaluations = 0;
  auto f = [&](const std::vector<double>& y) {
    ++evaluations;
    try {
      return weighted_sse(model, to_theta(y), dataset, analysed, sigma);
    } catch (const std::exception&) {
      return std::numeric_limits<double>::infinity();
    }
  };
  auto simplex = initial_simplex(coordinates, theta);
  std::vector<double> value(n + 1);
  for (std::size_t i = 0; i <= n; ++i) value[i] = f(simplex[i]);
  while (evaluations < max_evaluations && nelder_mead_iteration(simplex, value, f)) {
  }
  const auto best = static_cast<std::size_t>(std::min_element(value.begin(), value.end()) - value.begin());
  return to_theta(simplex[best]);
}

// From a start: the derivative-free searches, then the least-squares polish. The joint fit also
// matches peak features, so it may trade curve misfit for them; the comparison is on the curves, so
// the search's point is kept when the polish made them worse.
JointFitResult search_and_polish(ExtendedLawModel& model, std::vector<double> start, const Dataset& dataset,
                                 const std::vector<AnalysedTest>& analysed, const std::vector<double>& sigma,
                                 const JointFitOptions& joint) {
  for (std::size_t j = 0; j < start.size(); ++j) {
    const auto& spec = model.parameters()[j];
    start[j] = std::clamp(start[j], spec.lower, spec.upper);
  }
  start = simplex_search(model, start, dataset, analysed, sigma, kSimplexEvaluations);
  start = compass_search(model, start, dataset, analysed, sigma, kCompassPolishSweeps);
  for (std::size_t j = 0; j < start.size(); ++j)
    model.parameter(model.parameters()[j].name).initial = start[j];
  auto fit = fit_joint(model, dataset, analysed, joint);
  if (weighted_sse(model, fit.values, dataset, analysed, sigma) >
      weighted_sse(model, start, dataset, analysed, sigma)) {
    auto still = joint;
    still.max_iterations = 0;
    fit = fit_joint(model, dataset, analysed, still);
  }
  return fit;
}

ExtendedCalibration fit_with_effects(const Dataset& dataset, const CalibrationResult& base,
                                     const std::vector<const cl::Effect*>& effects,
                                     const JointFitOptions& options,
                                     const std::vector<std::vector<double>>& staged_starts) {
  const auto& analysed = base.staged.tests;
  const auto sigma = sigmas_of(base.joint);
  JointFitOptions search = options;
  search.covariance = false;
  search.variance_rounds = 0;
  search.huber = 0.0;
  search.max_iterations = std::min(options.max_iterations, kIntermediatePolishIterations);
  JointFitResult current = base.joint;
  std::vector<const cl::Effect*> so_far;
  std::vector<std::vector<double>> starts;
  for (std::size_t k = 0; k < effects.size(); ++k) {
    so_far.push_back(effects[k]);
    ExtendedLawModel model(base_specs_from(current), so_far, starts);
    // Effects fitted so far keep their values as starting point (the model's first entries).
    for (std::size_t j = cl::kParameterNames.size(); j < current.values.size(); ++j) {
      model.parameter(model.parameters()[j].name).initial = current.values[j];
    }
    const bool last = k + 1 == effects.size();
    auto start = model.initial_values();
    if (k < staged_starts.size() && staged_starts[k].size() == effects[k]->parameters().size()) {
      std::copy(staged_starts[k].begin(), staged_starts[k].end(),
                start.end() - static_cast<std::ptrdiff_t>(staged_starts[k].size()));
    } else {
      start = scanned_start(model, dataset, analysed, sigma);
    }
    auto fit = search_and_polish(model, std::move(start), dataset, analysed, sigma, last ? options : search);
    current = std::move(fit);
    starts.clear();
    std::size_t j = cl::kParameterNames.size();
    for (const auto* e : so_far) {
      std::vector<double> v;
      for (std::size_t i = 0; i < e->parameters().size(); ++i) v.push_back(current.values[j++]);
      starts.push_back(std::move(v));
    }
  }
  ExtendedCalibration out;
  const ExtendedLawModel final_model(base_specs_from(current), so_far, starts);
  out.parameters =
      to_bond_parameters(std::span<const double>(current.values).first(cl::kParameterNames.size()));
  out.effects = final_model.active_effects(current.values);
  out.fit = std::move(current);
  return out;
}

}  // namespace bondlab::calibration
