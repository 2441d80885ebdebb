#include "bondlab/diagnosis/where_they_differ.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "bondlab/calibration/effect_search.hpp"
#include "bondlab/diagnosis/segment_stats.hpp"

namespace bondlab::diagnosis {

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;

namespace {

// Per test, per sample: 1 on the samples compared, 0 elsewhere (the robust weights of a joint fit).
using Mask = std::vector<std::vector<double>>;

// A segment's samples and how far the two fits' predictions differ on them.
struct Spread {
  std::string label;
  double sum_squares = 0.0;  // Σ ((candidate − simpler)/σ)²
  std::size_t n = 0;
  std::vector<std::pair<std::size_t, std::size_t>> samples;  // (test, sample)
};

// Per test, the samples caught between two branches in a fit (cal::switch_gap, [begin, end)): left out,
// as in every comparison of the search.
using Gaps = std::vector<std::pair<std::size_t, std::size_t>>;
Gaps gaps_of(const cal::JointFitResult& fit, const cal::Dataset& dataset,
             const std::vector<cal::AnalysedTest>& analysed) {
  Gaps gaps;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t)
    gaps.push_back(cal::switch_gap(analysed[t], fit.tests[t].model, dataset.tests[t].type()));
  return gaps;
}

bool in_gap(const Gaps& gaps, std::size_t t, std::size_t i) {
  return i >= gaps[t].first && i < gaps[t].second;
}

std::map<std::tuple<int, double, cl::CurveBranch>, Spread> spreads(const cal::JointFitResult& simpler,
                                                               const cal::JointFitResult& candidate,
                                                               const cal::Dataset& dataset,
                                                               const std::vector<cal::AnalysedTest>& analysed,
                                                               const std::vector<double>& sigma) {
  std::map<std::tuple<int, double, cl::CurveBranch>, Spread> groups;
  const auto simpler_gaps = gaps_of(simpler, dataset, analysed);
  const auto candidate_gaps = gaps_of(candidate, dataset, analysed);
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    for (const auto& branch : analysed[t].segments.branches()) {
      SegmentStats key_stats;
      key_stats.test_type = test.type();
      key_stats.moment = test.is_moment();
      key_stats.normal_force = std::round(test.normal_force());
      key_stats.branch = branch.kind;
      auto& spread = groups[{test.kind(), key_stats.normal_force, key_stats.branch}];
      spread.label = segment_label(key_stats);
      for (std::size_t i = branch.range.begin; i < branch.range.end; ++i) {
        if (in_gap(simpler_gaps, t, i) || in_gap(candidate_gaps, t, i)) continue;
        const double d = (candidate.tests[t].model[i] - simpler.tests[t].model[i]) / sigma[t];
        spread.sum_squares += d * d;
        ++spread.n;
        spread.samples.emplace_back(t, i);
      }
    }
  }
  return groups;
}

// The samples of the segments on which the two fits differ by kDifferBy σ (rms) or more.
Mask differing_samples(const cal::JointFitResult& simpler, const cal::JointFitResult& candidate,
                       const cal::Dataset& dataset, const std::vector<cal::AnalysedTest>& analysed,
                       const std::vector<double>& sigma, std::vector<std::string>& labels) {
  Mask mask;
  for (const auto& test : dataset.tests) mask.emplace_back(test.size(), 0.0);
  for (const auto& [key, spread] : spreads(simpler, candidate, dataset, analysed, sigma)) {
    if (spread.n == 0 || spread.sum_squares < kDifferBy * kDifferBy * static_cast<double>(spread.n)) continue;
    labels.push_back(spread.label);
    for (const auto& [t, i] : spread.samples) mask[t][i] = 1.0;
  }
  return mask;
}

// Σ ((measured − model)/σ)² over the masked samples of test t.
double masked_sse(const std::vector<double>& model, const cal::Dataset& dataset,
                  const std::vector<double>& sigma, const Mask& mask, std::size_t t) {
  double sse = 0.0;
  for (std::size_t i = 0; i < mask[t].size(); ++i) {
    if (mask[t][i] == 0.0) continue;
    const double z = (dataset.tests[t].curve.force[i] - model[i]) / sigma[t];
    sse += z * z;
  }
  return sse;
}

// Σ over tests of n (1 − ρ)/(1 + ρ), ρ the lag-1 autocorrelation of the fit's normalised residuals
// over the masked samples (as the search counts them, diagnose.hpp).
double effective_count(const cal::JointFitResult& fit, const cal::Dataset& dataset,
                       const std::vector<double>& sigma, const Mask& mask) {
  double total = 0.0;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    double s0 = 0.0, s1 = 0.0, previous = 0.0;
    std::size_t n = 0;
    bool has_previous = false;
    for (std::size_t i = 0; i < mask[t].size(); ++i) {
      if (mask[t][i] == 0.0) {
        has_previous = false;
        continue;
      }
      const double r = (dataset.tests[t].curve.force[i] - fit.tests[t].model[i]) / sigma[t];
      s0 += r * r;
      if (has_previous) s1 += r * previous;
      previous = r;
      has_previous = true;
      ++n;
    }
    if (n == 0) continue;
    const double rho = s0 > 0.0 ? std::clamp(s1 / s0, 0.0, 0.999) : 0.0;
    total += std::max(1.0, static_cast<double>(n) * (1.0 - rho) / (1.0 + rho));
  }
  return total;
}

// What specimen scatter varies from one specimen to the next (calibration/synthetic.hpp): the
// stiffnesses and the strengths. m, n, μ and the effects' parameters are the material's.
constexpr const char* kSpecimenParameters[] = {"k_t", "k_c", "k_s", "R_tb", "R_cb", "R_s0"};

bool is_specimen_parameter(const std::string& name) {
  return std::find(std::begin(kSpecimenParameters), std::end(kSpecimenParameters), name) !=
         std::end(kSpecimenParameters);
}

cal::JointFitOptions masked_options(cal::JointFitOptions options, Mask mask) {
  options.covariance = false;
  options.variance_rounds = 0;
  options.huber = 0.0;
  options.weights = cal::JointFitWeights{1.0, 1.0, std::move(mask)};
  return options;
}

// `simpler` started at `values`; with `specimen_only`, everything but the specimen parameters held.
cal::ExtendedLawModel started_at(const cal::ExtendedLawModel& simpler, const std::vector<double>& values,
                                 bool specimen_only) {
  auto model = simpler;
  for (std::size_t j = 0; j < model.size(); ++j) {
    auto& spec = model.parameter(model.parameters()[j].name);
    spec.initial = std::clamp(values[j], spec.lower, spec.upper);
    if (specimen_only && !is_specimen_parameter(spec.name)) spec.fixed = true;
  }
  return model;
}

// The simpler model refitted on the masked samples: first one law for all of them (every parameter
// free), then, test by test, the specimen's own stiffnesses and strengths on its samples (its strength
// still matched to its measured peak) — what the simpler explanation may use, since specimen scatter
// draws them per specimen. Returns, per test, the refitted model's forces at every sample (its fit to
// everything where the test has no masked sample).
std::vector<std::vector<double>> refit_where_masked(const cal::ExtendedLawModel& simpler,
                                                    const cal::JointFitResult& simpler_fit, const Mask& mask,
                                                    const cal::Dataset& dataset,
                                                    const std::vector<cal::AnalysedTest>& analysed,
                                                    const cal::JointFitOptions& options) {
  const auto shared = cal::fit_joint(started_at(simpler, simpler_fit.values, false), dataset, analysed,
                                     masked_options(options, mask));
  const auto per_specimen = started_at(simpler, shared.values, true);
  std::vector<std::vector<double>> forces;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    if (std::none_of(mask[t].begin(), mask[t].end(), [](double m) { return m != 0.0; })) {
      forces.push_back(simpler_fit.tests[t].model);
      continue;
    }
    cal::Dataset one;
    one.tests.push_back(dataset.tests[t]);
    forces.push_back(cal::fit_joint(per_specimen, one, {analysed[t]}, masked_options(options, {mask[t]}))
                         .tests.front()
                         .model);
  }
  return forces;
}

}  // namespace

Disagreement compare_where_they_differ(const cal::ExtendedLawModel& simpler,
                                       const cal::JointFitResult& simpler_fit,
                                       const cal::ExtendedLawModel& candidate,
                                       const cal::JointFitResult& candidate_fit, const cal::Dataset& dataset,
                                       const std::vector<cal::AnalysedTest>& analysed,
                                       const std::vector<double>& sigma, const cal::JointFitOptions& joint) {
  Disagreement out;
  auto mask = differing_samples(simpler_fit, candidate_fit, dataset, analysed, sigma, out.segments);
  if (out.segments.empty()) return out;
  const auto simpler_refit = refit_where_masked(simpler, simpler_fit, mask, dataset, analysed, joint);
  const auto candidate_refit = refit_where_masked(candidate, candidate_fit, mask, dataset, analysed, joint);
  for (std::size_t t = 0; t < mask.size(); ++t) {
    // Samples a refit catches between two branches are left out of both sums.
    for (const auto* forces : {&simpler_refit[t], &candidate_refit[t]}) {
      const auto [begin, end] = cal::switch_gap(analysed[t], *forces, dataset.tests[t].type());
      for (std::size_t i = begin; i < end && i < mask[t].size(); ++i) mask[t][i] = 0.0;
    }
    out.samples += static_cast<std::size_t>(std::count(mask[t].begin(), mask[t].end(), 1.0));
    // Each explanation at its best on this test: refitted there, or as fitted to everything.
    out.sse_candidate += std::min(masked_sse(candidate_refit[t], dataset, sigma, mask, t),
                                  masked_sse(candidate_fit.tests[t].model, dataset, sigma, mask, t));
    out.sse_simpler += std::min(masked_sse(simpler_refit[t], dataset, sigma, mask, t),
                                masked_sse(simpler_fit.tests[t].model, dataset, sigma, mask, t));
  }
  if (out.samples == 0) return out;
  out.n_effective = effective_count(candidate_fit, dataset, sigma, mask);
  const auto n = static_cast<double>(out.samples);
  // A model cannot be better than the noise: the mean square is floored at 1, as in the search.
  const double delta_log_l =
      -0.5 * out.n_effective *
      (std::log(std::max(out.sse_candidate / n, 1.0)) - std::log(std::max(out.sse_simpler / n, 1.0)));
  const auto extra =
      static_cast<double>(candidate_fit.free_count) - static_cast<double>(simpler_fit.free_count);
  out.delta_bic = -2.0 * delta_log_l + extra * std::log(std::max(out.n_effective, 2.0));
  return out;
}

}  // namespace bondlab::diagnosis
