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

#include "bondlab/calibration/rotation_fit.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/diagnosis/where_they_differ.hpp"

namespace bondlab::diagnosis {

namespace cl = bondlab::contactlaw;
namespace cal = bondlab::calibration;

namespace {

// The effect search itself lives in calibration (effect_search.hpp); `bondlab calibrate --effects` uses it
// too.
using cal::base_specs_from;
using cal::ExtendedLawModel;
using cal::scanned_start;
using cal::search_and_polish;
using cal::sigmas_of;
using cal::switch_gap;
using cal::weighted_sse;

std::vector<std::vector<double>> residuals_of(const cal::JointFitResult& fit) {
  std::vector<std::vector<double>> r;
  r.reserve(fit.tests.size());
  for (const auto& t : fit.tests) r.push_back(t.residual);
  return r;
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

// Which effects compete: every registered one that can explain a rod curve (not one that draws a
// property per bond, not one that acts in rotation on data without rotation tests: nothing there
// could tell it from the base law), or the named ones.
std::vector<const cl::Effect*> candidate_pool(const DiagnoseOptions& options, bool rotation_data) {
  const auto& registry = cl::EffectRegistry::instance();
  if (options.effects.empty()) {
    std::vector<const cl::Effect*> pool;
    for (const auto* effect : registry.all())
      if (effect->fitted_as_candidate() && (rotation_data || !effect->uses_rotation()))
        pool.push_back(effect);
    return pool;
  }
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

// ΔBIC and ΔAIC of the candidate against the model it extends, both measured with the richer
// model's effective sample sizes (see the header).
void weigh_evidence(Candidate& c, const ModelFit& current) {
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
}

// How much of each flagged segment's excess error the candidate removes.
void weigh_flagged_segments(Candidate& c, const ModelFit& current) {
  c.removed.clear();
  c.explained = c.flagged_before = c.flagged_after = 0.0;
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
}

// Supported by the flagged segments: it explains one, or — for effects the base parameters partly
// absorb, so that no segment stands out — the evidence is overwhelming and no flagged segment gets
// worse; either way it removes enough of the flagged error as a whole (whatever the evidence, an
// effect that leaves it where it was is not what is missing: naming it would send the user after the
// wrong physics).
bool supported_by_flagged_segments(const Candidate& c, const DiagnoseOptions& options) {
  const bool explains = c.explained >= options.explains_fraction && c.flagged_after < c.flagged_before;
  const bool overwhelming =
      c.delta_bic <= options.overwhelming_delta_bic && c.flagged_after <= c.flagged_before * 1.001;
  const bool removes_enough = c.flagged_before == 0.0 || removed_share(c) >= options.min_removed_share;
  return c.delta_bic <= options.support_delta_bic && (explains || overwhelming) && removes_enough;
}

// A candidate the flagged segments do not support, though the evidence does, is weighed where it and
// the current model differ, against the current model refitted there, specimen by specimen
// (where_they_differ.hpp): an effect the base parameters absorb elsewhere (a residual cohesion taken up
// by μ, next to a flagged error that belongs to another effect) shows there, and one that is only a
// re-parametrisation of the base law or of specimen scatter does not. It must still leave no flagged
// segment worse. (With nothing flagged at all, the overwhelming evidence of
// supported_by_flagged_segments decides: a shear stiffness that grows with F_n is, test by test, a
// specimen's stiffness, and only the evidence across tests tells the two apart.)
void score(Candidate& c, const ModelFit& current, const Search& search, const DiagnoseOptions& options) {
  weigh_evidence(c, current);
  weigh_flagged_segments(c, current);
  c.supported = supported_by_flagged_segments(c, options);
  c.where_they_differ.reset();
  c.supported_where_they_differ = false;
  if (c.supported || c.delta_bic > options.support_delta_bic) return;
  const ExtendedLawModel simpler(base_specs_from(current.fit), current.effects, effect_values_of(current));
  const ExtendedLawModel richer(base_specs_from(c.model.fit), c.model.effects, effect_values_of(c.model));
  c.where_they_differ = compare_where_they_differ(simpler, current.fit, richer, c.model.fit, search.dataset,
                                                  search.analysed, search.sigma, search.joint);
  // "No worse" within kFlaggedNoWorse: the flagged segments belong to another effect, and a refit
  // that moves their error by a few per cent has not made them worse.
  constexpr double kFlaggedNoWorse = 1.02;
  c.supported_where_they_differ = !c.where_they_differ->segments.empty() &&
                                  c.where_they_differ->delta_bic <= options.support_delta_bic &&
                                  c.flagged_after <= c.flagged_before * kFlaggedNoWorse;
  c.supported = c.supported_where_they_differ;
}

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
  // bond_rolling on torsion data starts where the moment curves put it by themselves (k_r from their
  // slopes, M_b(F_n) from their peaks; rotation_fit.hpp) rather than from a scan of four parameters.
  if (model.effects().back()->name() == "bond_rolling") {
    if (const auto staged = cal::staged_rolling(search.dataset, search.analysed, search.staged.R_tb)) {
      auto start = model.initial_values();
      std::copy(staged->begin(), staged->end(), start.end() - static_cast<std::ptrdiff_t>(staged->size()));
      return start;
    }
  }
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
    score(c, current, search, options);
    step.candidates[i] = std::move(c);
  });
  if (repair_nestedness(search, current, step.candidates)) {
    run_parallel(step.candidates.size(),
                 [&](std::size_t i) { score(step.candidates[i], current, search, options); });
  }
  std::sort(step.candidates.begin(), step.candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.delta_bic < b.delta_bic; });
  // The best supported by the flagged segments first: what the data show plainly is explained before
  // what the base parameters absorb, which is then weighed against a model with less misfit elsewhere.
  for (const bool where_they_differ : {false, true}) {
    for (std::size_t i = 0; i < step.candidates.size() && !step.chosen; ++i) {
      const auto& c = step.candidates[i];
      if (c.supported && c.supported_where_they_differ == where_they_differ) step.chosen = i;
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

// "R_s0 from 3479 N to 3197 N (8.1 standard errors)".
std::string shift_text(const ParameterShift& shift) {
  std::ostringstream out;
  out << std::setprecision(4) << shift.name << " from " << shift.without << (shift.unit.empty() ? "" : " ")
      << shift.unit << " to " << shift.with << (shift.unit.empty() ? "" : " ") << shift.unit;
  if (shift.standard_error && *shift.standard_error > 0.0) {
    out << " (" << std::setprecision(2) << std::fabs(shift.with - shift.without) / *shift.standard_error
        << " standard errors)";
  }
  return out.str();
}

// "a, b and c"; with a separator, "a; b; c".
std::string joined(const std::vector<std::string>& items, const char* separator = nullptr) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const char* before = separator != nullptr ? separator : (i + 1 == items.size() ? " and " : ", ");
    text += (i == 0 ? "" : before) + items[i];
  }
  return text;
}

// How the result changes when the outliers are kept (Diagnosis::outliers_kept).
std::string kept_sentence(const Diagnosis& d) {
  if (!d.outliers_kept) return "";
  const auto& kept = *d.outliers_kept;
  std::vector<std::string> shifts;
  for (const auto& shift : kept.shifts) shifts.push_back(shift_text(shift));
  std::ostringstream out;
  out << " Kept in the fit, " << (d.outliers.size() == 1 ? "it" : "they") << " would "
      << (shifts.empty() ? "move no base parameter by more than " +
                               std::to_string(int(kShiftStandardErrors)) + " standard errors"
                         : "move " + joined(shifts))
      << "; the diagnosis would name "
      << (kept.missing_effects.empty() ? std::string("no missing effect") : joined(kept.missing_effects))
      << (kept.missing_effects == d.missing_effects ? " as it does without" : "")
      << ", the base law missing by rmse " << newtons(kept.base_rmse) << " = " << std::fixed
      << std::setprecision(2) << (kept.noise_rms > 0.0 ? kept.base_rmse / kept.noise_rms : 0.0)
      << " σ instead of " << std::defaultfloat << newtons(d.base.rmse) << " = " << std::fixed
      << std::setprecision(2) << (d.noise_rms > 0.0 ? d.base.rmse / d.noise_rms : 0.0) << " σ";
  if (!kept.degenerate.empty() && d.degenerate.empty())
    out << ", and its fit would be degenerate: " << kept.degenerate.front();
  out << ".";
  return out.str();
}

std::string outlier_sentence(const Diagnosis& d) {
  const auto& outliers = d.outliers;
  if (outliers.empty()) return "";
  std::string text = outliers.size() == 1 ? " Outlier test, left out of the fit and the effect search: "
                                          : " Outlier tests, left out of the fit and the effect search: ";
  for (std::size_t i = 0; i < outliers.size(); ++i) text += (i ? "; " : "") + outliers[i].describe();
  return text + "." + kept_sentence(d);
}

// "residual_cohesion (ΔBIC -648.1; where it and the base parameters differ — shear/residual/F_n=0kN,
// ... — ΔBIC -402.3 against them refitted there) — <description>".
std::string selected_part(const Candidate& c) {
  std::ostringstream part;
  part << c.effect->name() << " (ΔBIC " << std::fixed << std::setprecision(1) << c.delta_bic;
  if (c.supported_where_they_differ && c.where_they_differ) {
    constexpr std::size_t kShownSegments = 3;
    const auto& w = *c.where_they_differ;
    std::vector<std::string> shown(
        w.segments.begin(),
        w.segments.begin() + static_cast<std::ptrdiff_t>(std::min(w.segments.size(), kShownSegments)));
    if (w.segments.size() > kShownSegments)
      shown.push_back(std::to_string(w.segments.size() - kShownSegments) + " more");
    part << "; where it and the model without it differ (" << joined(shown) << "), ΔBIC " << w.delta_bic
         << " against that model refitted there";
  } else if (c.flagged_before > 0.0) {
    part << ", removes " << percent(std::max(removed_share(c), 0.0)) << " of the flagged error";
  } else {
    part << "; no segment was flagged: selected on the evidence alone";
  }
  part << ") — " << c.effect->description();
  return part.str();
}

std::string effects_verdict(const Diagnosis& d, const DiagnoseOptions& options) {
  std::string verdict = "Missing effect" + std::string(d.missing_effects.size() > 1 ? "s, in order: " : ": ");
  bool later = false;
  for (const auto& step : d.steps) {
    if (!step.chosen) continue;
    verdict += (later ? "; then " : "") + selected_part(step.candidates[*step.chosen]);
    later = true;
  }
  verdict += ". With " + effect_list(d.final_model.effects) + " the rmse " +
             rmse_change(d.base, d.final_model, d.noise_rms) + ".";
  if (d.unexplained.empty()) return verdict;
  const double final_in_noise = d.noise_rms > 0.0 ? d.final_model.rmse / d.noise_rms : 0.0;
  if (final_in_noise >= options.far_above_noise) {
    std::ostringstream part;
    part << " The misfit stays far above the noise (rmse " << newtons(d.final_model.rmse) << " = "
         << std::fixed << std::setprecision(2) << final_in_noise
         << " σ); still unexplained: " << listed(d.unexplained) << ".";
    return verdict + part.str();
  }
  return verdict + " Still beyond noise and not explained by any candidate: " + listed(d.unexplained) + ".";
}

std::string no_effect_verdict(const Diagnosis& d) {
  std::ostringstream part;
  part << "No missing effect is supported: the base law's misfit (rmse " << newtons(d.base.rmse) << ", "
       << std::fixed << std::setprecision(2) << (d.noise_rms > 0.0 ? d.base.rmse / d.noise_rms : 0.0)
       << " σ of the measurement noise σ = " << newtons(d.noise_rms)
       << ") is measurement noise and specimen scatter; no segment shows a systematic, consistent error.";
  return part.str();
}

std::string unexplained_verdict(const Diagnosis& d, const DiagnoseOptions& options) {
  std::string verdict =
      "No candidate explains the systematic misfit. Unexplained: " + listed(d.unexplained) + ".";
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
  if (!d.patterns.empty()) verdict += " Pattern: " + joined(d.patterns, "; ") + ".";
  return verdict + " This is the lead for writing a new effect (docs/effects.md).";
}

std::string compose_verdict(const Diagnosis& d, const DiagnoseOptions& options) {
  const bool base_flagged =
      std::any_of(d.base.segments.begin(), d.base.segments.end(), [](auto& s) { return s.systematic; });
  std::string verdict = !d.missing_effects.empty() ? effects_verdict(d, options)
                        : !base_flagged            ? no_effect_verdict(d)
                                                   : unexplained_verdict(d, options);
  for (const auto& note : d.degenerate) verdict += " Degenerate fit: " + note + ".";
  return verdict + outlier_sentence(d);
}

// After the first step, later steps refit only the effects that showed promise in it: they improved
// the fit, or explained a good part of a flagged segment while a larger misfit elsewhere masked the
// gain (crushing and re-stiffening next to an unexplained softening).
std::vector<const cl::Effect*> promising(const SelectionStep& first,
                                         const std::vector<const cl::Effect*>& remaining) {
  constexpr double kMaskedShare = 0.25;
  std::vector<const cl::Effect*> kept;
  for (const auto& c : first.candidates) {
    const bool promising_here = c.delta_bic < 0.0 || c.explained >= kMaskedShare;
    if (promising_here && std::find(remaining.begin(), remaining.end(), c.effect) != remaining.end())
      kept.push_back(c.effect);
  }
  return kept;
}

// Greedy forward selection over the effects, from d.base. The search goes on once nothing is flagged
// any more: an effect the base parameters partly absorb (a residual cohesion taken up by μ) shows no
// segment of its own, and is then named only on overwhelming evidence or where it and the selection
// so far differ (score()).
void forward_selection(Diagnosis& d, const Search& search, const std::vector<const cl::Effect*>& pool,
                       const DiagnoseOptions& options) {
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
    if (d.steps.empty()) remaining = promising(step, remaining);
    d.steps.push_back(std::move(step));
    if (!chose) break;
  }
  d.final_model = current;
  for (const auto* e : current.effects) d.missing_effects.emplace_back(e->name());
  for (const auto& s : current.segments) {
    if (s.systematic) d.unexplained.push_back(s);
  }
}

// The base law calibrated on d.data as `bondlab calibrate` does, refitted the way every candidate is,
// and the forward selection from it: every field of d that follows d.data.
void search_effects(Diagnosis& d, const std::vector<const cl::Effect*>& pool,
                    const DiagnoseOptions& options) {
  const auto& dataset = d.data;
  const auto calibration = cal::calibrate(dataset, options.calibration);
  d.degenerate = calibration.degenerate;
  d.calibrated = calibration.uncertainty;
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
  forward_selection(d, search, pool, options);
  d.patterns = describe_envelope_pattern(d.base.segments);
  for (auto& p : describe_patterns(d.base.segments)) d.patterns.push_back(std::move(p));
}

// The base parameters that move when the outliers are kept: by more than kShiftStandardErrors of
// their standard error without them, or, without one, by more than kShiftShare of their value.
std::vector<ParameterShift> parameter_shifts(const cal::Uncertainty& without, const cal::Uncertainty& with) {
  std::vector<ParameterShift> shifts;
  for (const auto& p : without.parameters) {
    const auto q = std::find_if(with.parameters.begin(), with.parameters.end(),
                                [&](const auto& other) { return other.name == p.name; });
    if (q == with.parameters.end() || p.fixed || !std::isfinite(p.value) || !std::isfinite(q->value))
      continue;
    const double change = std::fabs(q->value - p.value);
    const bool moved = p.standard_error && *p.standard_error > 0.0
                           ? change > kShiftStandardErrors * *p.standard_error
                           : change > kShiftShare * std::fabs(p.value);
    if (moved) shifts.push_back({p.name, p.unit, p.value, q->value, p.standard_error});
  }
  return shifts;
}

// The same diagnosis on the dataset with the outliers kept.
OutliersKept with_outliers_kept(const cal::Dataset& data, const Diagnosis& d,
                                const std::vector<const cl::Effect*>& pool, const DiagnoseOptions& options) {
  Diagnosis kept;
  kept.data = data;
  search_effects(kept, pool, options);
  OutliersKept out;
  out.missing_effects = kept.missing_effects;
  out.degenerate = kept.degenerate;
  out.base_rmse = kept.base.rmse;
  out.noise_rms = kept.noise_rms;
  out.shifts = parameter_shifts(d.calibrated, kept.calibrated);
  return out;
}

}  // namespace

std::vector<const cl::Effect*> candidate_effects(const DiagnoseOptions& options,
                                                 const cal::Dataset& dataset) {
  return candidate_pool(options, cal::has_rotation_tests(dataset));
}

Diagnosis diagnose(const cal::Dataset& measured, const DiagnoseOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  Diagnosis d;
  const auto pool = candidate_effects(options, measured);

  // 0. Densely logged tests thinned to the resolution the comparison works at.
  const auto thinned = cal::decimate(measured, options.comparison_samples_per_test);
  d.samples_measured = measured.sample_count();
  d.samples_compared = thinned.data.sample_count();
  for (const std::size_t k : thinned.stride) d.stride = std::max(d.stride, k);

  // 1. Tests that disagree with what the others predict for them are named and left out of
  // everything that follows.
  d.outliers = cal::find_outliers(thinned.data, cal::analyse_dataset(thinned.data));
  std::vector<std::size_t> left_out;
  for (const auto& o : d.outliers) left_out.push_back(o.index);
  d.data = cal::without_tests(thinned.data, left_out);

  // 2. The base law and the forward selection over the effects; with outliers, the same with them kept.
  search_effects(d, pool, options);
  if (!d.outliers.empty()) d.outliers_kept = with_outliers_kept(thinned.data, d, pool, options);

  // 3. The verdict, in words.
  d.verdict = compose_verdict(d, options);
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return d;
}

}  // namespace bondlab::diagnosis
