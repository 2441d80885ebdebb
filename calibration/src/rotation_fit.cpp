#include "bondlab/calibration/rotation_fit.hpp"

#include <algorithm>
#include <array>
#include <set>
#include <stdexcept>

#include "bondlab/calibration/envelope_fit.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

bool has_rotation_tests(const Dataset& dataset) {
  return std::any_of(dataset.tests.begin(), dataset.tests.end(),
                     [](const MeasuredTest& t) { return t.is_rotation_test(); });
}

namespace {

// The torsion tests' peak moments, and the positive normal forces among them.
std::vector<PeakPoint> torsion_peaks(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                     std::vector<double>* slopes, std::set<double>* positive_levels) {
  std::vector<PeakPoint> peaks;
  for (std::size_t t = 0; t < dataset.tests.size() && t < analysed.size(); ++t) {
    const auto& test = dataset.tests[t];
    if (test.type() != cl::TestType::torsion || !test.is_moment()) continue;
    const auto& f = analysed[t].features;
    if (slopes != nullptr && f.stiffness > 0.0) slopes->push_back(f.stiffness);
    if (f.has_peak && f.peak_force > 0.0) {
      peaks.push_back({test.normal_force(), f.peak_force, f.peak_stderr > 0.0 ? f.peak_stderr : f.sigma});
      if (positive_levels != nullptr && test.normal_force() > 0.0)
        positive_levels->insert(test.normal_force());
    }
  }
  return peaks;
}

}  // namespace

void widen_rolling_to_profile(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                              const JointFitResult& fit, Uncertainty& uncertainty) {
  constexpr double kLimit = 20.0;  // bond_rolling's bound of m_r
  const auto peaks = torsion_peaks(dataset, analysed, nullptr, nullptr);
  std::size_t m0 = 0;
  try {
    m0 = fit.index("bond_rolling.M_b0");
  } catch (const std::invalid_argument&) {
    return;
  }
  const std::array<double, 3> estimate{fit.values[m0], fit.value("bond_rolling.m_r"),
                                       fit.value("bond_rolling.n_r")};
  for (const auto& [name, which] :
       {std::pair<const char*, std::size_t>{"bond_rolling.m_r", 1}, {"bond_rolling.n_r", 2}}) {
    for (auto& p : uncertainty.parameters) {
      if (p.name != name || !p.ci95_low || !p.ci95_high || p.fixed) continue;
      const auto profile = envelope_profile_interval(peaks, fit.value("R_tb"), 0.0, estimate, which, kLimit);
      if (!profile || !(profile->low < *p.ci95_low || profile->high > *p.ci95_high)) continue;
      p.ci95_low = std::min(*p.ci95_low, profile->low);
      p.ci95_high = std::max(*p.ci95_high, profile->high);
      constexpr const char* kWhy = "95 % interval widened to the profile likelihood on the torsion peaks";
      p.note = p.note.empty() ? kWhy : p.note + "; " + kWhy;
    }
  }
}

std::optional<std::vector<double>> staged_rolling(const Dataset& dataset,
                                                  const std::vector<AnalysedTest>& analysed, double R_tb,
                                                  double m_r, double n_r) {
  std::vector<double> slopes;
  std::set<double> positive_levels;
  const auto peaks = torsion_peaks(dataset, analysed, &slopes, &positive_levels);
  if (slopes.empty() || peaks.empty() || !(R_tb > 0.0)) return std::nullopt;
  std::nth_element(slopes.begin(), slopes.begin() + static_cast<std::ptrdiff_t>(slopes.size() / 2),
                   slopes.end());
  const double k_r = slopes[slopes.size() / 2];
  EnvelopeFitOptions options;
  options.R_tb = R_tb;
  options.mu = 0.0;  // no friction cap on the bond's moment
  options.initial = {0.0, m_r, n_r};
  const bool exponents = positive_levels.size() >= 2;
  options.fixed = {false, !exponents, !exponents};
  const auto fit = fit_envelope(peaks, options);
  if (!fit.converged) return std::vector<double>{k_r, peaks.front().peak, m_r, n_r};
  return std::vector<double>{k_r, fit.values[0], fit.values[1], fit.values[2]};
}

}  // namespace bondlab::calibration
