#include "bondlab/calibration/bootstrap.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "bondlab/calibration/random.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/interrupt.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

namespace {

// Stratified resamples: per test kind, as many tests as it has, drawn with replacement. Drawn
// first, in order, so that a seed gives the same ones however many threads then fit them.
std::vector<std::vector<std::size_t>> draw_resamples(const Dataset& dataset, int replicates,
                                                     std::uint64_t seed) {
  std::map<int, std::vector<std::size_t>> strata;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) strata[dataset.tests[t].kind()].push_back(t);
  SplitMix64 rng(seed);
  std::vector<std::vector<std::size_t>> draws(static_cast<std::size_t>(std::max(replicates, 0)));
  for (auto& draw : draws) {
    for (const auto& [type, members] : strata) {
      for (std::size_t k = 0; k < members.size(); ++k) draw.push_back(members[rng.below(members.size())]);
    }
  }
  return draws;
}

// Runs fit_one(r) for every replicate on `threads` workers (0: one per core); the first exception
// is rethrown once they have stopped, and a signal stops them between two replicates.
template <class FitOne>
void fit_in_parallel(std::size_t count, unsigned threads, const FitOne& fit_one) {
  const std::size_t workers =
      std::clamp<std::size_t>(threads > 0 ? threads : std::thread::hardware_concurrency(), 1, count + 1);
  std::atomic<std::size_t> next{0}, done{0};
  std::vector<std::jthread> pool;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  for (std::size_t k = 0; k < workers; ++k) {
    pool.emplace_back([&] {
      // A signal (common/interrupt.hpp) stops the bootstrap between two replicates.
      for (std::size_t r = next++; r < count && !interrupt_requested(); r = next++) {
        try {
          fit_one(r);
          ++done;
        } catch (...) {
          const std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    });
  }
  pool.clear();  // joins
  if (failure) std::rethrow_exception(failure);
  throw_if_interrupted(
      [&] {
        return "after " + std::to_string(done.load()) + " of " + std::to_string(count) +
               " bootstrap replicates; nothing was written: the bootstrap keeps no checkpoint and starts "
               "over";
      },
      Continuation::rerun);
}

// Mean, standard deviation and the 2.5 % / 97.5 % quantiles (linear interpolation) of each
// parameter over the converged replicates.
void summarise_replicates(BootstrapResult& out, std::vector<std::optional<std::vector<double>>>& fitted,
                          std::size_t p) {
  std::vector<std::vector<double>> samples(p);
  for (auto& values : fitted) {
    if (!values) {
      ++out.failed;
      continue;
    }
    ++out.replicates;
    for (std::size_t j = 0; j < p; ++j) samples[j].push_back((*values)[j]);
    out.samples.push_back(std::move(*values));
  }
  out.mean.assign(p, 0.0);
  out.standard_error.assign(p, 0.0);
  out.ci95_low.assign(p, 0.0);
  out.ci95_high.assign(p, 0.0);
  for (std::size_t j = 0; j < p; ++j) {
    auto& v = samples[j];
    if (v.empty()) continue;
    double sum = 0.0;
    for (const double x : v) sum += x;
    out.mean[j] = sum / static_cast<double>(v.size());
    double ss = 0.0;
    for (const double x : v) ss += (x - out.mean[j]) * (x - out.mean[j]);
    out.standard_error[j] = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
    std::sort(v.begin(), v.end());
    auto quantile = [&](double q) {
      const double position = q * static_cast<double>(v.size() - 1);
      const auto lo = static_cast<std::size_t>(std::floor(position));
      const auto hi = std::min(lo + 1, v.size() - 1);
      return v[lo] + (position - static_cast<double>(lo)) * (v[hi] - v[lo]);
    };
    out.ci95_low[j] = quantile(0.025);
    out.ci95_high[j] = quantile(0.975);
  }
}

}  // namespace

BootstrapResult bootstrap_tests(const LawModel& model, const Dataset& dataset,
                                const std::vector<AnalysedTest>& analysed, int replicates, std::uint64_t seed,
                                JointFitOptions options, unsigned threads) {
  BootstrapResult out;
  const std::size_t p = model.size();
  for (const auto& spec : model.parameters()) out.names.push_back(spec.name);
  options.covariance = false;
  // Each replicate starts at the full-data optimum (the model's start values). Given the full-data
  // fit's weights (variance factors and robust weights: each test brings its own along), one solve
  // with them held is the replicate's estimate — the fast bootstrap of robust M-estimators
  // (Salibian-Barrera & Zamar 2002); without them, one round re-estimates the weights. The solver's
  // tolerances stay those of the full fit: stopped early, a replicate stays near its start (the
  // full-data optimum) along the m–n ridge, and the intervals come out too narrow.
  const std::optional<JointFitWeights> full_weights = std::move(options.weights);
  options.weights.reset();
  options.variance_rounds = full_weights ? 0 : std::min(options.variance_rounds, 1);
  const auto draws = draw_resamples(dataset, replicates, seed);
  std::vector<std::optional<std::vector<double>>> fitted(draws.size());
  const auto fit_one = [&](std::size_t r) {
    Dataset resampled;
    resampled.source = dataset.source;
    std::vector<AnalysedTest> resampled_analysis;
    auto replicate_options = options;
    if (full_weights) {
      replicate_options.weights = JointFitWeights{full_weights->curve_scale, full_weights->peak_scale, {}};
    }
    for (const std::size_t t : draws[r]) {
      resampled.tests.push_back(dataset.tests[t]);
      resampled_analysis.push_back(analysed[t]);
      if (full_weights && t < full_weights->robust.size())
        replicate_options.weights->robust.push_back(full_weights->robust[t]);
    }
    const auto fit = fit_joint(model, resampled, resampled_analysis, replicate_options);
    if (fit.converged) fitted[r] = fit.values;
  };
  fit_in_parallel(draws.size(), threads, fit_one);
  summarise_replicates(out, fitted, p);
  return out;
}

void write_bootstrap_laws_csv(const std::filesystem::path& path, const BootstrapResult& bootstrap) {
  namespace cl = bondlab::contactlaw;
  std::vector<std::size_t> columns;
  for (const auto name : cl::kParameterNames) {
    const auto at = std::find(bootstrap.names.begin(), bootstrap.names.end(), name);
    if (at == bootstrap.names.end())
      throw std::invalid_argument("bootstrap result has no parameter '" + std::string(name) + "'");
    columns.push_back(static_cast<std::size_t>(at - bootstrap.names.begin()));
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out << "sample";
    for (const auto name : cl::kParameterNames) {
      std::string unit(cl::parameter_unit(name));
      std::replace(unit.begin(), unit.end(), '/', '_');
      out << "," << name;
      if (unit == "N_m") unit = "N_per_m";
      if (!unit.empty()) out << "_" << unit;
    }
    out << "\n";
    out.precision(17);
    for (std::size_t s = 0; s < bootstrap.samples.size(); ++s) {
      out << s + 1;
      for (const auto c : columns) {
        const double v = bootstrap.samples[s][c];
        out << ",";
        if (std::isinf(v))
          out << (v > 0 ? "inf" : "-inf");
        else
          out << v;
      }
      out << "\n";
    }
  });
}

}  // namespace bondlab::calibration
