#include "bondlab/diagnosis/diagnose.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::diagnosis {

namespace cl = bondlab::contactlaw;
namespace cal = bondlab::calibration;

namespace {

// Samples caught between two branches: in a test that fails (tension, shear), those between the
// measured peak and the model's — where one curve has already dropped and the other has not. Their
// misfit is the strength mismatch of that specimen (specimen scatter moves the measured peak), which
// the peak features already carry; counted as curve misfit they dwarf everything else and reward any
// effect that blurs the drop. They are left out of every comparison of curves.
std::pair<std::size_t, std::size_t> switch_gap(const cal::AnalysedTest& a, const std::vector<double>& model,
                                               contactlaw::TestType type) {
  if (type == cl::TestType::compression || !a.segments.has_peak || !a.segments.brittle || model.empty())
    return {0, 0};
  // The model's drop: the first sample that falls below three quarters of the force before it.
  std::size_t model_peak = model.size();
  double running_max = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (i > 0 && running_max > 0.0 && model[i] < 0.75 * running_max && model[i - 1] >= 0.75 * running_max) {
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
  if (end - begin > std::max<std::size_t>(3, model.size() / 20)) return {0, 0};
  return {begin, end};  // [begin, end)
}

std::vector<std::vector<double>> residuals_of(const cal::JointFitResult& fit) {
  std::vector<std::vector<double>> r;
  r.reserve(fit.tests.size());
  for (const auto& t : fit.tests) r.push_back(t.residual);
  return r;
}

std::vector<double> sigmas_of(const cal::JointFitResult& fit) {
  std::vector<double> s;
  s.reserve(fit.tests.size());
  for (const auto& t : fit.tests) s.push_back(t.sigma > 0.0 ? t.sigma : 1.0);
  return s;
}

// Effective number of independent samples of each test, from the lag-1 autocorrelation of the
// normalised residuals: n (1 − ρ)/(1 + ρ).
std::vector<double> effective_sizes(const cal::JointFitResult& fit) {
  std::vector<double> sizes;
  for (const auto& t : fit.tests) {
    const auto& r = t.residual;
    double s0 = 0.0, s1 = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!std::isfinite(r[i])) continue;
      s0 += r[i] * r[i];
      ++n;
      if (i + 1 < r.size() && std::isfinite(r[i + 1])) s1 += r[i] * r[i + 1];
    }
    const double rho = s0 > 0.0 ? std::clamp(s1 / s0, 0.0, 0.999) : 0.0;
    sizes.push_back(std::max(1.0, static_cast<double>(n) * (1.0 - rho) / (1.0 + rho)));
  }
  return sizes;
}

// Gaussian log-likelihood of the σ-weighted residuals with one common variance factor, counting
// N_eff = Σ n_eff,t independent samples: −½ N_eff log(SSE / N), SSE = Σ (r/σ_t)², floored at N (a
// model cannot be better than the noise).
double effective_log_likelihood(const cal::JointFitResult& fit, const std::vector<double>& sizes) {
  double sse = 0.0;
  double n = 0.0;
  for (const auto& test : fit.tests) {
    const double s = test.sigma > 0.0 ? test.sigma : 1.0;
    for (const double r : test.residual) {
      if (!std::isfinite(r)) continue;
      sse += (r / s) * (r / s);
      n += 1.0;
    }
  }
  if (n == 0.0) return 0.0;
  double n_eff = 0.0;
  for (const double size : sizes) n_eff += size;
  return -0.5 * n_eff * std::log(std::max(sse / n, 1.0));
}

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s;
}

ModelFit make_model_fit(std::vector<const cl::Effect*> effects, cal::JointFitResult fit,
                        const cal::Dataset& dataset, const std::vector<cal::AnalysedTest>& analysed,
                        const SegmentThresholds& thresholds, double peak_scatter) {
  for (std::size_t t = 0; t < fit.tests.size(); ++t) {
    const auto [begin, end] = switch_gap(analysed[t], fit.tests[t].model, dataset.tests[t].type());
    for (std::size_t i = begin; i < end && i < fit.tests[t].residual.size(); ++i) {
      fit.tests[t].residual[i] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  ModelFit m;
  m.effects = std::move(effects);
  m.segments = segment_statistics(dataset, analysed, residuals_of(fit), sigmas_of(fit), thresholds);
  if (peak_scatter > 0.0) {
    std::vector<double> model_peaks(fit.tests.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t t = 0; t < fit.tests.size(); ++t) {
      if (fit.tests[t].peak_feature) model_peaks[t] = fit.tests[t].model_peak;
    }
    auto envelope = envelope_statistics(dataset, analysed, model_peaks, peak_scatter, thresholds);
    m.segments.insert(m.segments.end(), envelope.begin(), envelope.end());
    std::stable_sort(m.segments.begin(), m.segments.end(),
                     [](const SegmentStats& a, const SegmentStats& b) { return a.excess() > b.excess(); });
  }
  double z2 = 0.0, r2 = 0.0;
  std::size_t n = 0;
  for (const auto& t : fit.tests) {
    const double s = t.sigma > 0.0 ? t.sigma : 1.0;
    double test_r2 = 0.0;
    std::size_t test_n = 0;
    for (const double r : t.residual) {
      if (!std::isfinite(r)) continue;
      z2 += (r / s) * (r / s);
      test_r2 += r * r;
      ++test_n;
    }
    r2 += test_r2;
    n += test_n;
    m.test_rmse.push_back(test_n > 0 ? std::sqrt(test_r2 / static_cast<double>(test_n)) : 0.0);
  }
  m.rmse = n > 0 ? std::sqrt(r2 / static_cast<double>(n)) : 0.0;
  m.rmse_in_noise = n > 0 ? std::sqrt(z2 / static_cast<double>(n)) : 0.0;
  const auto sizes = effective_sizes(fit);
  m.n_effective = sum(sizes);
  m.log_likelihood = effective_log_likelihood(fit, sizes);
  m.fit = std::move(fit);
  return m;
}

std::string effect_list(const std::vector<const cl::Effect*>& effects) {
  std::string s;
  for (const auto* e : effects) s += (s.empty() ? "" : " + ") + std::string(e->name());
  return s.empty() ? "base law" : "base law + " + s;
}

// Base-parameter specs for extended fits: start at the current fit's values, keep held ones held.
std::vector<cal::ParameterSpec> base_specs_from(const cal::JointFitResult& fit) {
  std::vector<cal::ParameterSpec> specs(
      fit.parameters.begin(),
      fit.parameters.begin() + static_cast<std::ptrdiff_t>(cl::kParameterNames.size()));
  for (std::size_t i = 0; i < specs.size(); ++i)
    specs[i].initial = std::clamp(fit.values[i], specs[i].lower, specs[i].upper);
  return specs;
}

// Values of the effects in `fit` (an ExtendedLawModel fit), as start values for the next step.
std::vector<std::vector<double>> effect_values_of(const ModelFit& model) {
  std::vector<std::vector<double>> starts;
  std::size_t k = cl::kParameterNames.size();
  for (const auto* e : model.effects) {
    std::vector<double> v;
    for (std::size_t i = 0; i < e->parameters().size(); ++i) v.push_back(model.fit.values[k++]);
    starts.push_back(std::move(v));
  }
  return starts;
}

// Weighted sum of squared residuals of a model over the whole dataset, Σ ((measured − model)/σ_t)².
// (switch_gap samples left out).
double weighted_sse(const cal::LawModel& model, std::span<const double> theta, const cal::Dataset& dataset,
                    const std::vector<cal::AnalysedTest>& analysed, const std::vector<double>& sigma) {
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

// Values to scan for one effect parameter: its zero, its typical value and a spread over its range
// (logarithmic for non-negative ranges, whose scale is unknown a priori).
std::vector<double> scan_values(const cl::EffectParameter& p, int count) {
  std::vector<double> values{p.zero, p.typical};
  if (p.lower >= 0.0) {
    const double lo = std::max(p.lower, std::max(std::fabs(p.typical), 1e-300) / 30.0);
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

// Start values for the newest effect of `model`: a scan of its parameters with everything else held.
// Brittle switches and thresholds make the objective piecewise smooth in an effect's parameters (a
// softening length, a slack), so a gradient method started at one guess stalls; the scan finds the
// basin, the joint fit then refines it.
std::vector<double> scanned_start(const ExtendedLawModel& model, const cal::Dataset& dataset,
                                  const std::vector<cal::AnalysedTest>& analysed,
                                  const std::vector<double>& sigma) {
  auto theta = model.initial_values();
  const auto* effect = model.effects().back();
  const auto parameters = effect->parameters();
  const std::size_t offset = theta.size() - parameters.size();
  std::vector<std::vector<double>> axes;
  for (const auto& p : parameters) axes.push_back(scan_values(p, parameters.size() == 1 ? 24 : 9));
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
                                   const cal::Dataset& dataset,
                                   const std::vector<cal::AnalysedTest>& analysed,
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
    step[j] = 0.2 * (scale > 0.0 ? scale : 1.0);
  }
  double best = weighted_sse(model, theta, dataset, analysed, sigma);
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    bool improved = false;
    for (std::size_t j = 0; j < theta.size(); ++j) {
      if (step[j] == 0.0) continue;
      bool moved = false;
      for (const double direction : {1.0, -1.0}) {
        for (int expand = 0; expand < 4; ++expand) {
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
          step[j] *= 2.0;
        }
        if (moved) break;
      }
      if (!moved) step[j] *= 0.4;
      improved = improved || moved;
    }
    if (!improved && sweep > 2) break;
  }
  return theta;
}

// Nelder–Mead on the free parameters, in coordinates scaled by each parameter's magnitude (the
// adaptive coefficients of Gao & Han 2012 for a dozen dimensions). Derivative-free, so it steps over
// the misfit's jumps where a failure moves past a sample, and as a simplex it follows the valleys
// along which an effect trades off against base parameters — which a coordinate search cannot.
std::vector<double> simplex_search(const ExtendedLawModel& model, std::vector<double> theta,
                                   const cal::Dataset& dataset,
                                   const std::vector<cal::AnalysedTest>& analysed,
                                   const std::vector<double>& sigma, int max_evaluations) {
  const auto& specs = model.parameters();
  std::vector<std::size_t> free;
  std::vector<double> scale;
  const std::size_t newest =
      model.effects().empty() ? theta.size() : theta.size() - model.effects().back()->parameters().size();
  for (std::size_t j = 0; j < theta.size(); ++j) {
    if (specs[j].fixed) continue;
    double s = std::fabs(theta[j]);
    if (j >= newest) s = std::max(s, std::fabs(model.effects().back()->parameters()[j - newest].typical));
    if (j >= cl::kParameterNames.size() && s == 0.0)
      s = std::max(std::fabs(specs[j].upper - specs[j].lower) * 0.01, 1e-12);
    free.push_back(j);
    scale.push_back(s > 0.0 ? s : 1.0);
  }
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
  const double dn = static_cast<double>(n);
  const double alpha = 1.0, beta = 1.0 + 2.0 / dn, gamma = 0.75 - 1.0 / (2.0 * dn), delta = 1.0 - 1.0 / dn;
  std::vector<std::vector<double>> simplex(n + 1, std::vector<double>(n));
  for (std::size_t k = 0; k < n; ++k) simplex[0][k] = theta[free[k]] / scale[k];
  for (std::size_t i = 1; i <= n; ++i) {
    simplex[i] = simplex[0];
    // Base parameters: 10 % of their value. The newest effect's: half its typical value, whatever it
    // starts at, so that the simplex explores the effect's scale from the start.
    const bool effect_parameter = free[i - 1] >= newest;
    simplex[i][i - 1] +=
        effect_parameter ? 0.5 : (simplex[0][i - 1] != 0.0 ? 0.1 * std::fabs(simplex[0][i - 1]) : 0.5);
  }
  std::vector<double> value(n + 1);
  for (std::size_t i = 0; i <= n; ++i) value[i] = f(simplex[i]);
  while (evaluations < max_evaluations) {
    std::vector<std::size_t> order(n + 1);
    for (std::size_t i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return value[a] < value[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[n - 1];
    if (value[worst] - value[best] <= 1e-10 * std::fabs(value[best])) break;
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
  }
  const auto best = static_cast<std::size_t>(std::min_element(value.begin(), value.end()) - value.begin());
  return to_theta(simplex[best]);
}

// From a start: the derivative-free searches, then the least-squares polish. The joint fit also
// matches peak features, so it may trade curve misfit for them; the comparison is on the curves, so
// the search's point is kept when the polish made them worse.
cal::JointFitResult search_and_polish(ExtendedLawModel& model, std::vector<double> start,
                                      const cal::Dataset& dataset,
                                      const std::vector<cal::AnalysedTest>& analysed,
                                      const std::vector<double>& sigma, const cal::JointFitOptions& joint) {
  for (std::size_t j = 0; j < start.size(); ++j) {
    const auto& spec = model.parameters()[j];
    start[j] = std::clamp(start[j], spec.lower, spec.upper);
  }
  start = simplex_search(model, start, dataset, analysed, sigma, 1500);
  start = compass_search(model, start, dataset, analysed, sigma, 4);
  for (std::size_t j = 0; j < start.size(); ++j)
    model.parameter(model.parameters()[j].name).initial = start[j];
  auto fit = cal::fit_joint(model, dataset, analysed, joint);
  if (weighted_sse(model, fit.values, dataset, analysed, sigma) >
      weighted_sse(model, start, dataset, analysed, sigma)) {
    auto still = joint;
    still.max_iterations = 0;
    fit = cal::fit_joint(model, dataset, analysed, still);
  }
  return fit;
}

template <class Job>
void run_parallel(std::size_t count, const Job& job) {
  const std::size_t threads =
      std::max<std::size_t>(1, std::min<std::size_t>(count, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  for (std::size_t t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < count; i = next++) {
        try {
          job(i);
        } catch (...) {
          const std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    });
  }
  for (auto& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
}

std::map<std::string, const SegmentStats*> by_label(const std::vector<SegmentStats>& segments) {
  std::map<std::string, const SegmentStats*> map;
  for (const auto& s : segments) map[segment_label(s)] = &s;
  return map;
}

// The share of the flagged error (excess over noise, summed over the flagged segments) a candidate
// removes; 0 when nothing was flagged.
double removed_share(const Candidate& c) {
  return c.flagged_before > 0.0 ? 1.0 - c.flagged_after / c.flagged_before : 0.0;
}

void score(Candidate& c, const ModelFit& current, const DiagnoseOptions& options) {
  // Both models measured with the richer model's effective sample sizes (see the header).
  const auto sizes = effective_sizes(c.model.fit);
  const double n_eff = sum(sizes);
  // A nested model cannot be worse than the one it extends (its zero values give that one back); a
  // fit that ended worse stalled, and counts as no improvement.
  const double delta_log_l = std::max(
      effective_log_likelihood(c.model.fit, sizes) - effective_log_likelihood(current.fit, sizes), 0.0);
  const double delta_k =
      static_cast<double>(c.model.fit.free_count) - static_cast<double>(current.fit.free_count);
  c.delta_bic = -2.0 * delta_log_l + delta_k * std::log(std::max(n_eff, 2.0));
  c.delta_aic = -2.0 * delta_log_l + 2.0 * delta_k;
  const auto after = by_label(c.model.segments);
  for (const auto& s : current.segments) {
    if (!s.systematic) continue;
    const auto it = after.find(segment_label(s));
    const double excess_after = it == after.end() ? s.excess() : it->second->excess();
    const double removed = s.excess() > 0.0 ? 1.0 - excess_after / s.excess() : 0.0;
    c.removed.emplace_back(segment_label(s), removed);
    c.explained = std::max(c.explained, removed);
    c.flagged_before += s.excess();
    c.flagged_after += excess_after;
  }
  // Either it explains a flagged segment, or — for effects the base parameters partly absorb, so
  // that no segment stands out (a residual cohesion taken up by a larger μ, a weaker peak under
  // tension taken up by m and n) — the evidence is overwhelming and no flagged segment gets worse.
  const bool explains = c.explained >= options.explains_fraction && c.flagged_after < c.flagged_before;
  const bool overwhelming =
      c.delta_bic <= options.overwhelming_delta_bic && c.flagged_after <= c.flagged_before * 1.001;
  // Whatever the evidence, an effect that leaves (almost) all of the flagged error where it was is
  // not what is missing: naming it would send the user after the wrong physics.
  const bool removes_enough = c.flagged_before == 0.0 || removed_share(c) >= options.min_removed_share;
  c.supported = c.delta_bic <= options.support_delta_bic && (explains || overwhelming) && removes_enough;
}

std::string percent(double share) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(0) << 100.0 * share << " %";
  return out.str();
}

std::string newtons(double value) {
  std::ostringstream out;
  out << std::setprecision(4) << value << " N";
  return out.str();
}

// Which effects compete: every registered one, or the named ones.
std::vector<const cl::Effect*> candidate_pool(const DiagnoseOptions& options) {
  const auto& registry = cl::EffectRegistry::instance();
  if (options.effects.empty()) return registry.all();
  std::vector<const cl::Effect*> pool;
  for (const auto& name : options.effects) {
    const auto* effect = registry.find(name);
    if (effect == nullptr) {
      throw std::invalid_argument("unknown effect '" + name + "'; known effects: " + registry.names());
    }
    pool.push_back(effect);
  }
  return pool;
}

// One noise figure for the whole dataset: the rms of the per-test noise, weighted by samples.
double noise_rms_of(const std::vector<double>& noise, const cal::Dataset& dataset) {
  double s2 = 0.0;
  std::size_t n = 0;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    s2 += noise[t] * noise[t] * static_cast<double>(dataset.tests[t].size());
    n += dataset.tests[t].size();
  }
  return n > 0 ? std::sqrt(s2 / static_cast<double>(n)) : 0.0;
}

// Candidates are compared, not reported with error bars: one weighted least-squares solve each.
constexpr int kComparisonIterations = 60;
cal::JointFitOptions comparison_options(cal::JointFitOptions joint) {
  joint.covariance = false;
  joint.variance_rounds = 0;
  joint.huber = 0.0;  // least squares, as the comparison criterion
  joint.max_iterations = std::min(joint.max_iterations, kComparisonIterations);
  return joint;
}

// What every step of the search shares.
struct Search {
  const cal::Dataset& dataset;
  const std::vector<cal::AnalysedTest>& analysed;
  std::vector<double> sigma;
  cal::JointFitOptions joint;
  SegmentThresholds thresholds;
  double peak_scatter = 0.0;
  cl::BondParameters staged;
  [[nodiscard]] ModelFit model_fit(std::vector<const cl::Effect*> effects, cal::JointFitResult fit) const {
    return make_model_fit(std::move(effects), std::move(fit), dataset, analysed, thresholds, peak_scatter);
  }
  [[nodiscard]] double sse(const cal::LawModel& model, std::span<const double> theta) const {
    return weighted_sse(model, theta, dataset, analysed, sigma);
  }
};

// The base law refitted by exactly the procedure every candidate goes through (simplex and compass
// search, then least squares), started from the calibration: the candidates are compared with
// this, so an improvement is the effect's, not a better optimiser's.
ModelFit refit_base(const Search& search, const cal::JointFitResult& calibrated) {
  ExtendedLawModel reference(base_specs_from(calibrated), {});
  auto refit = search_and_polish(reference, reference.initial_values(), search.dataset, search.analysed,
                                 search.sigma, search.joint);
  if (search.sse(reference, refit.values) > search.sse(reference, calibrated.values)) {
    refit = calibrated;  // the calibration's own optimum was better: keep it
  }
  return search.model_fit({}, std::move(refit));
}

// Start values for `effects` (current selection + one new effect): a scan of the new effect's
// parameters from the current fit, the same from the staged (per-test) estimates of the base
// parameters, and — after the first step — the values this effect reached on the base law.
std::vector<double> candidate_start(const Search& search, const ExtendedLawModel& model,
                                    const std::vector<cal::ParameterSpec>& base_specs,
                                    const std::vector<const cl::Effect*>& effects,
                                    const std::vector<std::vector<double>>& starts,
                                    const Candidate* first_step) {
  auto start = scanned_start(model, search.dataset, search.analysed, search.sigma);
  // The staged estimates read each branch on its own (a stiffness from the elastic branch's slope),
  // so they are not yet bent to compensate the missing effect the way the joint fit's are (a slack
  // makes the joint fit lower k_s; the staged slope stays right).
  {
    ExtendedLawModel staged_model(base_specs, effects, starts);
    for (std::size_t j = 0; j < cl::kParameterNames.size(); ++j) {
      auto& spec = staged_model.parameter(staged_model.parameters()[j].name);
      if (!spec.fixed) {
        spec.initial =
            std::clamp(cl::get_parameter(search.staged, cl::kParameterNames[j]), spec.lower, spec.upper);
      }
    }
    const auto staged_start = scanned_start(staged_model, search.dataset, search.analysed, search.sigma);
    if (search.sse(model, staged_start) < search.sse(model, start)) start = staged_start;
  }
  // This effect's own fit on the base law may sit in a better basin for the parameters it couples to
  // (k_c for a crushing effect, say). Each of its values is taken over only where it lowers the
  // misfit, so what the current selection fitted elsewhere is kept.
  if (first_step != nullptr) {
    const auto& values = first_step->model.fit.values;
    const std::size_t count = first_step->effect->parameters().size();
    std::vector<std::pair<std::size_t, double>> offers;
    for (std::size_t j = 0; j < cl::kParameterNames.size(); ++j) offers.emplace_back(j, values[j]);
    for (std::size_t j = 0; j < count; ++j)
      offers.emplace_back(start.size() - count + j, values[values.size() - count + j]);
    double best = search.sse(model, start);
    for (const auto& [j, value] : offers) {
      auto trial = start;
      trial[j] = value;
      const double sse = search.sse(model, trial);
      if (sse < best) {
        best = sse;
        start = std::move(trial);
      }
    }
  }
  return start;
}

// Nestedness repair: a candidate whose fit, with its new effect switched off, beats the current
// model has found a better optimum of the current model itself. The current model is then refitted
// from there, so that no candidate is credited with what was only a better start for the base
// parameters. Returns whether `current` changed.
bool repair_nestedness(const Search& search, ModelFit& current, const std::vector<Candidate>& candidates) {
  const auto base_specs = base_specs_from(current.fit);
  const auto starts = effect_values_of(current);
  const ExtendedLawModel current_model(base_specs, current.effects, starts);
  double best = search.sse(current_model, current.fit.values);
  std::optional<std::vector<double>> better;
  for (const auto& c : candidates) {
    const std::size_t count = c.effect->parameters().size();
    std::vector<double> without(c.model.fit.values.begin(),
                                c.model.fit.values.end() - static_cast<std::ptrdiff_t>(count));
    const double sse = search.sse(current_model, without);
    if (sse < best * (1.0 - 1e-9)) {
      best = sse;
      better = std::move(without);
    }
  }
  if (!better) return false;
  ExtendedLawModel model(base_specs, current.effects, starts);
  for (std::size_t j = 0; j < better->size(); ++j) {
    auto& spec = model.parameter(model.parameters()[j].name);
    spec.initial = std::clamp((*better)[j], spec.lower, spec.upper);
  }
  auto refit = cal::fit_joint(model, search.dataset, search.analysed, search.joint);
  if (!(search.sse(model, refit.values) < best)) {
    // Keep the better start itself: evaluate it without moving.
    auto still = search.joint;
    still.max_iterations = 0;
    refit = cal::fit_joint(model, search.dataset, search.analysed, still);
  }
  current = search.model_fit(current.effects, std::move(refit));
  return true;
}

// One step of the forward selection: every remaining effect added to the current selection, fitted,
// scored against it and ranked.
SelectionStep selection_step(const Search& search, ModelFit& current,
                             const std::vector<const cl::Effect*>& remaining, const SelectionStep* first,
                             const DiagnoseOptions& options) {
  SelectionStep step;
  step.candidates.resize(remaining.size());
  const auto base_specs = base_specs_from(current.fit);
  const auto starts = effect_values_of(current);
  run_parallel(remaining.size(), [&](std::size_t i) {
    auto effects = current.effects;
    effects.push_back(remaining[i]);
    ExtendedLawModel model(base_specs, effects, starts);
    const Candidate* on_base = nullptr;
    if (first != nullptr) {
      for (const auto& c : first->candidates) {
        if (c.effect == remaining[i]) on_base = &c;
      }
    }
    auto start = candidate_start(search, model, base_specs, effects, starts, on_base);
    auto fit = search_and_polish(model, std::move(start), search.dataset, search.analysed, search.sigma,
                                 search.joint);
    Candidate c;
    c.effect = remaining[i];
    c.model = search.model_fit(std::move(effects), std::move(fit));
    score(c, current, options);
    step.candidates[i] = std::move(c);
  });
  if (repair_nestedness(search, current, step.candidates)) {
    for (auto& c : step.candidates) {
      c.removed.clear();
      c.explained = c.flagged_before = c.flagged_after = 0.0;
      score(c, current, options);
    }
  }
  std::sort(step.candidates.begin(), step.candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.delta_bic < b.delta_bic; });
  for (std::size_t i = 0; i < step.candidates.size(); ++i) {
    if (step.candidates[i].supported) {
      step.chosen = i;
      break;
    }
  }
  return step;
}

// "falls from 177.8 N (7.1 σ) to 150.2 N (6.0 σ)", σ the one noise figure of the dataset.
std::string rmse_change(const ModelFit& before, const ModelFit& after, double noise) {
  const auto in_noise = [&](double rmse) {
    std::ostringstream out;
    out << std::fixed << std::setprecision(2) << (noise > 0.0 ? rmse / noise : 0.0) << " σ";
    return out.str();
  };
  // Within 0.05 % the change is rounding, not a direction.
  constexpr double kSameRmse = 5e-4;
  const double change = after.rmse - before.rmse;
  const std::string verb = std::fabs(change) <= kSameRmse * before.rmse ? "stays at about"
                           : change < 0.0                               ? "falls from"
                                                                        : "rises from";
  std::string text = verb + " " + newtons(before.rmse) + " (" + in_noise(before.rmse) + ")";
  if (verb != "stays at about") text += " to " + newtons(after.rmse) + " (" + in_noise(after.rmse) + ")";
  return text;
}

std::string listed(const std::vector<SegmentStats>& segments) {
  std::string text;
  for (std::size_t i = 0; i < segments.size(); ++i) text += (i ? "; " : "") + describe(segments[i]);
  return text;
}

std::string outlier_sentence(const std::vector<cal::OutlierTest>& outliers) {
  if (outliers.empty()) return "";
  std::string text = outliers.size() == 1 ? " Outlier test, left out of the fit and the effect search: "
                                          : " Outlier tests, left out of the fit and the effect search: ";
  for (std::size_t i = 0; i < outliers.size(); ++i) text += (i ? "; " : "") + outliers[i].describe();
  return text + ".";
}

std::string compose_verdict(const Diagnosis& d, const DiagnoseOptions& options) {
  const bool base_flagged =
      std::any_of(d.base.segments.begin(), d.base.segments.end(), [](auto& s) { return s.systematic; });
  std::string verdict;
  if (!d.missing_effects.empty()) {
    verdict = "Missing effect" + std::string(d.missing_effects.size() > 1 ? "s, in order: " : ": ");
    bool later = false;
    for (const auto& step : d.steps) {
      if (!step.chosen) continue;
      const auto& c = step.candidates[*step.chosen];
      std::ostringstream part;
      part << (later ? "; then " : "") << c.effect->name() << " (ΔBIC " << std::fixed << std::setprecision(1)
           << c.delta_bic;
      if (c.flagged_before > 0.0) {
        part << ", removes " << percent(std::max(removed_share(c), 0.0)) << " of the flagged error";
      } else {
        part << "; no segment was flagged: selected on the evidence alone";
      }
      part << ") — " << c.effect->description();
      verdict += part.str();
      later = true;
    }
    verdict += ". With " + effect_list(d.final_model.effects) + " the rmse " +
               rmse_change(d.base, d.final_model, d.noise_rms) + ".";
    if (!d.unexplained.empty())
      verdict += " Still beyond noise and not explained by any candidate: " + listed(d.unexplained) + ".";
  } else if (!base_flagged) {
    std::ostringstream part;
    part << "No missing effect is supported: the base law's misfit (rmse " << newtons(d.base.rmse) << ", "
         << std::fixed << std::setprecision(2) << (d.noise_rms > 0.0 ? d.base.rmse / d.noise_rms : 0.0)
         << " σ of the measurement noise σ = " << newtons(d.noise_rms)
         << ") is measurement noise and specimen scatter; no segment shows a systematic, consistent error.";
    verdict = part.str();
  } else {
    verdict = "No candidate explains the systematic misfit. Unexplained: " + listed(d.unexplained) + ".";
    if (!d.steps.empty() && !d.steps.front().candidates.empty()) {
      const auto& best = d.steps.front().candidates.front();
      std::ostringstream part;
      part << " The best candidate, " << best.effect->name() << ", removes "
           << percent(std::max(removed_share(best), 0.0)) << " of the flagged error (at most "
           << percent(std::max(best.explained, 0.0)) << " of one segment's; ΔBIC " << std::fixed
           << std::setprecision(1) << best.delta_bic << "; with it the rmse "
           << rmse_change(d.base, best.model, d.noise_rms) << "); an effect must remove at least "
           << percent(options.min_removed_share) << " to be named.";
      verdict += part.str();
    }
    if (!d.patterns.empty()) {
      verdict += " Pattern: ";
      for (std::size_t i = 0; i < d.patterns.size(); ++i) verdict += (i ? "; " : "") + d.patterns[i];
      verdict += ".";
    }
    verdict += " This is the lead for writing a new effect (docs/effects.md).";
  }
  for (const auto& note : d.degenerate) verdict += " Degenerate fit: " + note + ".";
  return verdict + outlier_sentence(d.outliers);
}

}  // namespace

Diagnosis diagnose(const cal::Dataset& measured, const DiagnoseOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  Diagnosis d;
  const auto pool = candidate_pool(options);

  // 0. Densely logged tests thinned to the resolution the comparison works at.
  const auto thinned = cal::decimate(measured, options.comparison_samples_per_test);
  d.samples_measured = measured.sample_count();
  d.samples_compared = thinned.data.sample_count();
  for (const std::size_t k : thinned.stride) d.stride = std::max(d.stride, k);

  // 1. Tests that disagree with their replicates are named and left out of everything that follows.
  d.outliers = cal::find_outliers(thinned.data, cal::analyse_dataset(thinned.data));
  {
    std::vector<std::size_t> left_out;
    for (const auto& o : d.outliers) left_out.push_back(o.index);
    d.data = cal::without_tests(thinned.data, left_out);
  }
  const auto& dataset = d.data;

  // 2. The base law, calibrated as `bondlab calibrate` does.
  const auto calibration = cal::calibrate(dataset, options.calibration);
  d.degenerate = calibration.degenerate;
  const auto& analysed = calibration.staged.tests;
  for (const auto& a : analysed) d.noise.push_back(a.features.noise);
  d.noise_rms = noise_rms_of(d.noise, dataset);
  d.peak_scatter = cal::replicate_scatter(dataset, analysed, "peak", /*robust=*/false);
  const Search search{dataset,
                      analysed,
                      sigmas_of(calibration.joint),
                      comparison_options(options.calibration.joint),
                      options.thresholds,
                      d.peak_scatter,
                      calibration.staged.parameters};
  d.base = refit_base(search, calibration.joint);

  // 3. Greedy forward selection over the effects.
  ModelFit current = d.base;
  std::vector<const cl::Effect*> remaining = pool;
  while (!remaining.empty() && static_cast<int>(current.effects.size()) < options.max_effects) {
    auto step =
        selection_step(search, current, remaining, d.steps.empty() ? nullptr : &d.steps.front(), options);
    if (d.steps.empty()) d.base = current;  // a nestedness repair of the base law is the base law
    const bool chose = step.chosen.has_value();
    if (chose) {
      current = step.candidates[*step.chosen].model;
      remaining.erase(std::find(remaining.begin(), remaining.end(), step.candidates[*step.chosen].effect));
    }
    // Later steps refit only the effects that showed promise in the first step (improved the fit,
    // or explained most of a flagged segment while a larger misfit elsewhere masked the gain).
    if (d.steps.empty()) {
      std::vector<const cl::Effect*> promising;
      for (const auto& c : step.candidates) {
        const bool promising_here = c.delta_bic < 0.0 || c.explained >= 0.5;  // a larger misfit may mask it
        if (promising_here && std::find(remaining.begin(), remaining.end(), c.effect) != remaining.end()) {
          promising.push_back(c.effect);
        }
      }
      remaining = promising;
    }
    d.steps.push_back(std::move(step));
    if (!chose) break;
    if (std::none_of(current.segments.begin(), current.segments.end(), [](auto& s) { return s.systematic; }))
      break;
  }
  d.patterns = describe_envelope_pattern(d.base.segments);
  for (auto& p : describe_patterns(d.base.segments)) d.patterns.push_back(std::move(p));
  d.final_model = current;
  for (const auto* e : current.effects) d.missing_effects.emplace_back(e->name());
  for (const auto& s : current.segments) {
    if (s.systematic) d.unexplained.push_back(s);
  }

  // 4. The verdict, in words.
  d.verdict = compose_verdict(d, options);
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return d;
}

ExtendedCalibration fit_with_effects(const cal::Dataset& dataset, const cal::CalibrationResult& base,
                                     const std::vector<const cl::Effect*>& effects,
                                     const cal::JointFitOptions& options) {
  const auto& analysed = base.staged.tests;
  const auto sigma = sigmas_of(base.joint);
  cal::JointFitOptions search = options;
  search.covariance = false;
  search.variance_rounds = 0;
  search.huber = 0.0;
  search.max_iterations = std::min(options.max_iterations, 60);
  cal::JointFitResult current = base.joint;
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
    auto fit = search_and_polish(model, scanned_start(model, dataset, analysed, sigma), dataset, analysed,
                                 sigma, last ? options : search);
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
      cal::to_bond_parameters(std::span<const double>(current.values).first(cl::kParameterNames.size()));
  out.effects = final_model.active_effects(current.values);
  out.fit = std::move(current);
  return out;
}

}  // namespace bondlab::diagnosis
