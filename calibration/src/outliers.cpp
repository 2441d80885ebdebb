#include "bondlab/calibration/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {

// 1.4826 · MAD estimates the standard deviation of a normal sample.
constexpr double kMadToSigma = 1.482602218505602;
// Floor of the relative scatter: noise-free synthetic replicates would otherwise make any rounding
// difference infinitely significant.
constexpr double kMinimumScatter = 1e-3;

using Condition = std::pair<int, long long>;  // type, normal force rounded to the newton

Condition condition_of(const MeasuredTest& test) {
  return {static_cast<int>(test.type()), std::llround(test.normal_force())};
}

std::optional<double> feature_of(const AnalysedTest& a, const std::string& feature) {
  if (feature == "peak") {
    if (a.features.has_peak && a.features.peak_force > 0.0) return a.features.peak_force;
    return std::nullopt;
  }
  if (a.features.stiffness > 0.0) return a.features.stiffness;
  return std::nullopt;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Member {
  std::size_t index;
  double value;
};

std::map<Condition, std::vector<Member>> members_by_condition(const Dataset& dataset,
                                                              const std::vector<AnalysedTest>& analysed,
                                                              const std::string& feature,
                                                              const std::vector<std::size_t>& skip) {
  std::map<Condition, std::vector<Member>> groups;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    if (std::find(skip.begin(), skip.end(), t) != skip.end()) continue;
    if (const auto value = feature_of(analysed[t], feature))
      groups[condition_of(dataset.tests[t])].push_back({t, *value});
  }
  return groups;
}

// What the other conditions say about this one's value: for the stiffness, the median of the same
// type at other normal forces; for a shear peak, the straight line through the medians of the two
// nearest other normal forces. nullopt where there is no other condition.
std::optional<double> reference_value(const std::map<Condition, std::vector<Member>>& groups,
                                      const Condition& condition, const std::string& feature) {
  std::vector<std::pair<double, double>> others;  // normal force, median value
  for (const auto& [c, members] : groups) {
    if (c.first != condition.first || c == condition) continue;
    std::vector<double> values;
    for (const auto& m : members) values.push_back(m.value);
    others.emplace_back(static_cast<double>(c.second), median(values));
  }
  if (others.empty()) return std::nullopt;
  if (feature == "stiffness" || condition.first != static_cast<int>(cl::TestType::shear)) {
    std::vector<double> values;
    for (const auto& o : others) values.push_back(o.second);
    return median(values);
  }
  const double f_n = static_cast<double>(condition.second);
  std::sort(others.begin(), others.end(), [&](const auto& a, const auto& b) {
    return std::fabs(a.first - f_n) < std::fabs(b.first - f_n);
  });
  if (others.size() == 1 || others[0].first == others[1].first) return others[0].second;
  const auto& [f0, v0] = others[0];
  const auto& [f1, v1] = others[1];
  return v0 + (v1 - v0) * (f_n - f0) / (f1 - f0);
}

}  // namespace

std::string OutlierTest::describe() const {
  std::ostringstream out;
  out.precision(4);
  out << test_id << ": its " << (feature == "peak" ? "strength" : "stiffness") << " " << value
      << (feature == "peak" ? " N" : " N/m") << " is " << std::abs(100.0 * deviation) << " % "
      << (deviation < 0.0 ? "below" : "above") << " its replicates' " << replicates
      << (feature == "peak" ? " N" : " N/m") << " (" << std::abs(robust_z)
      << " times the replicate scatter of " << 100.0 * scatter << " %)";
  return out.str();
}

double replicate_scatter(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                         const std::string& feature, bool robust, const std::vector<std::size_t>& skip) {
  std::vector<double> deviations;
  for (const auto& [condition, members] : members_by_condition(dataset, analysed, feature, skip)) {
    const std::size_t n = members.size();
    if (n < 2) continue;
    double mean = 0.0;
    for (const auto& m : members) mean += m.value / static_cast<double>(n);
    // A deviation from the mean of n has variance s²(n − 1)/n: rescaled to one specimen's.
    const double to_one = std::sqrt(static_cast<double>(n) / static_cast<double>(n - 1));
    for (const auto& m : members) deviations.push_back(std::fabs(m.value - mean) / mean * to_one);
  }
  if (deviations.empty()) return 0.0;
  const double mad = std::max(kMadToSigma * median(deviations), kMinimumScatter);
  if (robust) return mad;
  double ss = 0.0;
  for (const double d : deviations) ss += d * d;
  return std::max(mad, std::sqrt(ss / static_cast<double>(deviations.size())));
}

std::vector<OutlierTest> find_outliers(const Dataset& dataset, const std::vector<AnalysedTest>& analysed) {
  std::map<std::size_t, OutlierTest> found;
  for (const std::string feature : {"peak", "stiffness"}) {
    const double s = replicate_scatter(dataset, analysed, feature);
    if (!(s > 0.0)) continue;
    const auto groups = members_by_condition(dataset, analysed, feature, {});
    for (const auto& [condition, members] : groups) {
      const std::size_t n = members.size();
      if (n < 2) continue;
      std::optional<OutlierTest> candidate;
      if (n >= 3) {
        for (const auto& m : members) {
          std::vector<double> others;
          for (const auto& o : members) {
            if (o.index != m.index) others.push_back(o.value);
          }
          const double centre = median(others);
          const double deviation = (m.value - centre) / centre;
          // The median of the others scatters too: about s·sqrt(π/(2(n − 1))).
          const double spread = s * std::sqrt(1.0 + 1.5708 / static_cast<double>(n - 1));
          const double z = deviation / spread;
          if (std::fabs(z) >= kOutlierZ && std::fabs(deviation) >= kOutlierShare &&
              (!candidate || std::fabs(z) > std::fabs(candidate->robust_z))) {
            candidate = OutlierTest{m.index, "", feature, m.value, centre, 0.0, deviation, z, s};
          }
        }
      } else {
        const auto reference = reference_value(groups, condition, feature);
        if (!reference) continue;
        const auto& a = members[0];
        const auto& b = members[1];
        const auto& odd = std::fabs(a.value - *reference) >= std::fabs(b.value - *reference) ? a : b;
        const auto& twin = &odd == &a ? b : a;
        const double deviation = (odd.value - twin.value) / twin.value;
        const double z = deviation / (s * std::sqrt(2.0));  // the difference of two specimens
        const double from_reference = (odd.value - *reference) / (*reference * s);
        if (std::fabs(z) >= kOutlierZ && std::fabs(deviation) >= kOutlierShare &&
            std::fabs(from_reference) >= kReferenceZ) {
          candidate = OutlierTest{odd.index, "", feature, odd.value, twin.value, *reference, deviation, z, s};
        }
      }
      if (!candidate) continue;
      candidate->test_id = dataset.tests[candidate->index].id();
      const auto it = found.find(candidate->index);
      if (it == found.end() || std::fabs(it->second.robust_z) < std::fabs(candidate->robust_z))
        found[candidate->index] = *candidate;
    }
  }
  std::vector<OutlierTest> out;
  for (auto& [index, outlier] : found) out.push_back(std::move(outlier));
  return out;
}

Dataset without_tests(const Dataset& dataset, const std::vector<std::size_t>& indices) {
  Dataset out;
  out.source = dataset.source;
  out.unknown_columns = dataset.unknown_columns;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    if (std::find(indices.begin(), indices.end(), t) == indices.end()) out.tests.push_back(dataset.tests[t]);
  }
  return out;
}

}  // namespace bondlab::calibration
