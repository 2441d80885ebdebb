#include "bondlab/calibration/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>
#include <optional>
#include <sstream>

#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {

// 1.4826 · MAD estimates the standard deviation of a normal sample.
constexpr double kMadToSigma = 1.482602218505602;
// Floor of the relative scatter: noise-free synthetic replicates would otherwise make any rounding
// difference infinitely significant.
constexpr double kMinimumScatter = 1e-3;

using Condition = std::pair<int, long long>;  // type, normal force rounded to the newton

Condition condition_of(const MeasuredTest& test) { return {test.kind(), std::llround(test.normal_force())}; }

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

}  // namespace

std::string OutlierTest::describe() const {
  const bool peak = feature == "peak";
  const char* unit = peak ? " N" : " N/m";
  std::ostringstream out;
  out.precision(4);
  out << test_id << ": its " << (peak ? "strength " : "stiffness ") << value << unit << " is "
      << std::abs(100.0 * deviation) << " % " << (deviation < 0.0 ? "below" : "above") << " the " << reference
      << unit << " the other tests predict for it (" << std::abs(robust_z)
      << " times the specimens' scatter of " << 100.0 * scatter
      << " %, the prediction's own uncertainty included)";
  if (replicates > 0.0) out << "; its replicates' median " << replicates << unit;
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

namespace {

// ---- Leave-one-out judgement (see outliers.hpp) ----

// The scale of the specimens' scatter (scatter_without): the left-out deviations pooled with
// kPriorDegreesOfFreedom pseudo-deviations of kPriorScatter, the upper end of an honest batch's
// scatter; a robust scale of at least kMinimumRobustScatter clips them.
constexpr double kPriorScatter = 0.05;
constexpr double kPriorDegreesOfFreedom = 4.0;
constexpr double kMinimumRobustScatter = 0.02;
// The envelope: points farther than this many robust standard deviations from the least-squares line
// are set aside before it is refitted ...
constexpr double kSetAsideZ = 3.0;
// ... when there are at least this many (four degrees of freedom): the residuals of fewer say little
// about which point is off.
constexpr std::size_t kSetAsideMinimumPoints = 6;
// At most one test in this many is named an outlier: beyond that, "the others" are no reference.
constexpr std::size_t kTestsPerOutlier = 4;

struct Sample {
  std::size_t index = 0;  // into the dataset
  Condition condition;
  double x = 0.0;      // position along the envelope (0 in a family of one level)
  double y = 0.0;      // log of the feature's value
  double value = 0.0;  // the value [N or N/m]
};

// Tests whose feature the others predict: the shear peaks along the envelope, the tension peaks, the
// crushing forces, and the stiffness of each test type.
struct Family {
  std::string feature;    // "peak" or "stiffness"
  bool envelope = false;  // a line in x (the shear peaks); else one level
  std::vector<Sample> samples;
};

// What the others say about one test: the log value, and the variance of that prediction in units
// of one specimen's variance.
struct Prediction {
  double y = 0.0;
  double variance = 0.0;
};

// The variance of the median of n values in units of one value's: the mean's 1/n for n <= 2, the
// median's asymptotic π/(2n) beyond.
double median_variance(std::size_t n) {
  const auto count = static_cast<double>(n);
  return n <= 2 ? 1.0 / count : 1.5707963267948966 / count;
}

Prediction level_prediction(const std::vector<const Sample*>& others) {
  std::vector<double> y;
  for (const auto* o : others) y.push_back(o->y);
  return {median(y), median_variance(y.size())};
}

std::size_t distinct_positions(const std::vector<const Sample*>& points) {
  std::vector<double> x;
  for (const auto* p : points) x.push_back(p->x);
  std::sort(x.begin(), x.end());
  return static_cast<std::size_t>(std::unique(x.begin(), x.end()) - x.begin());
}

// The least-squares line through the points at x0, and its variance there in units of one point's.
Prediction least_squares_at(const std::vector<const Sample*>& points, double x0) {
  const auto n = static_cast<double>(points.size());
  double mean_x = 0.0, mean_y = 0.0;
  for (const auto* p : points) {
    mean_x += p->x / n;
    mean_y += p->y / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (const auto* p : points) {
    sxx += (p->x - mean_x) * (p->x - mean_x);
    sxy += (p->x - mean_x) * (p->y - mean_y);
  }
  const double slope = sxy / sxx;
  return {mean_y + slope * (x0 - mean_x), 1.0 / n + (x0 - mean_x) * (x0 - mean_x) / sxx};
}

// The envelope through the points at x0: a least-squares line, refitted once without the points
// farther than kSetAsideZ robust standard deviations from it (a second defective specimen among
// them) where there are enough points to tell, as long as two positions remain.
Prediction envelope_prediction(const std::vector<const Sample*>& points, double x0) {
  if (distinct_positions(points) < 2) return level_prediction(points);
  if (points.size() < kSetAsideMinimumPoints) return least_squares_at(points, x0);
  std::vector<double> distance;
  for (const auto* p : points) distance.push_back(std::fabs(p->y - least_squares_at(points, p->x).y));
  const double scale = std::max(kMadToSigma * median(distance), kMinimumRobustScatter);
  std::vector<const Sample*> kept;
  for (std::size_t j = 0; j < points.size(); ++j) {
    if (distance[j] <= kSetAsideZ * scale) kept.push_back(points[j]);
  }
  return least_squares_at(distinct_positions(kept) < 2 ? points : kept, x0);
}

Prediction predict(const Family& family, const std::vector<const Sample*>& points, double x0) {
  return family.envelope ? envelope_prediction(points, x0) : level_prediction(points);
}

// The family's samples but those at `left_out` (indices into it).
std::vector<const Sample*> all_but(const Family& family, std::initializer_list<std::size_t> left_out) {
  std::vector<const Sample*> points;
  for (std::size_t j = 0; j < family.samples.size(); ++j) {
    if (std::find(left_out.begin(), left_out.end(), j) == left_out.end())
      points.push_back(&family.samples[j]);
  }
  return points;
}

// Each sample's log deviation from what the rest predicts, divided by sqrt(1 + that prediction's
// variance) — one specimen's scatter, were the prediction exact — for every sample but `without`, the
// rest being the family without both.
std::vector<double> left_out_deviations(const Family& family, std::size_t without) {
  std::vector<double> deviations;
  for (std::size_t j = 0; j < family.samples.size(); ++j) {
    if (j == without) continue;
    const auto rest = all_but(family, {j, without});
    if (rest.empty()) continue;
    const auto p = predict(family, rest, family.samples[j].x);
    deviations.push_back(std::fabs(family.samples[j].y - p.y) / std::sqrt(1.0 + p.variance));
  }
  return deviations;
}

// The tension strength that scales F_n along Eq. 1's envelope: the median tension peak, else the
// paper's.
double tension_strength(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                        const std::vector<std::size_t>& skip) {
  std::vector<double> peaks;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    if (dataset.tests[t].type() != cl::TestType::tension) continue;
    if (std::find(skip.begin(), skip.end(), t) != skip.end()) continue;
    if (const auto peak = feature_of(analysed[t], "peak")) peaks.push_back(*peak);
  }
  return peaks.empty() ? cl::paper_rod().R_tb : median(peaks);
}

// Along Eq. 1, log R_sb is a straight line in log(1 + F_n/R_tb) for m = 1, and nearly one for any
// m; F_n <= 0 leaves the peak at R_s0.
double envelope_position(double normal_force, double R_tb) {
  return std::log1p(std::max(normal_force, 0.0) / R_tb);
}

std::vector<Family> families_of(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                const std::string& feature, const std::vector<std::size_t>& skip) {
  const double R_tb = tension_strength(dataset, analysed, skip);
  std::map<int, Family> by_type;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    if (std::find(skip.begin(), skip.end(), t) != skip.end()) continue;
    const auto value = feature_of(analysed[t], feature);
    if (!value) continue;
    const auto& test = dataset.tests[t];
    auto& family = by_type[test.kind()];
    family.feature = feature;
    family.envelope = feature == "peak" && test.type() == cl::TestType::shear;
    const double x = family.envelope ? envelope_position(test.normal_force(), R_tb) : 0.0;
    family.samples.push_back({t, condition_of(test), x, std::log(*value), *value});
  }
  std::vector<Family> families;
  for (auto& [type, family] : by_type) families.push_back(std::move(family));
  return families;
}

// The specimens' scatter of a feature, for judging sample k of family f, from the left-out deviations
// of every other sample, pooled over the feature's families — k left out of its own family's, so that
// it does not inflate the scale it is judged by (an externally studentised residual). Their mean
// square, each deviation clipped at kSetAsideZ robust standard deviations (another defective specimen
// among them), is pooled with kPriorDegreesOfFreedom pseudo-deviations of kPriorScatter: a dozen
// deviations put a median-based scale anywhere between half and twice the truth, five (one specimen at
// each of five normal forces) even more, and a few lucky ones must not shrink the scale a sound
// specimen is then judged by; the data can still widen it (a batch that scatters more, an envelope
// that Eq. 1 does not follow).
double scatter_without(const std::vector<Family>& families, std::size_t f, std::size_t k) {
  std::vector<double> pooled;
  for (std::size_t g = 0; g < families.size(); ++g) {
    const auto d = left_out_deviations(families[g], g == f ? k : families[g].samples.size());
    pooled.insert(pooled.end(), d.begin(), d.end());
  }
  const double robust =
      pooled.empty() ? kPriorScatter : std::max(kMadToSigma * median(pooled), kMinimumRobustScatter);
  double squares = kPriorDegreesOfFreedom * kPriorScatter * kPriorScatter;
  for (const double d : pooled) squares += std::pow(std::min(d, kSetAsideZ * robust), 2);
  return std::sqrt(squares / (kPriorDegreesOfFreedom + static_cast<double>(pooled.size())));
}

// Whether a test disagrees with its own replicates (when it has any) by kReferenceZ scatters: a
// whole condition off moves every replicate, and is the law's misfit, not a defective specimen.
bool apart_from_replicates(const Family& family, std::size_t k, double scatter, double& replicates) {
  std::vector<double> twins;
  for (std::size_t j = 0; j < family.samples.size(); ++j) {
    if (j != k && family.samples[j].condition == family.samples[k].condition)
      twins.push_back(family.samples[j].y);
  }
  replicates = 0.0;
  if (twins.empty()) return true;
  const double centre = median(twins);
  replicates = std::exp(centre);
  const double apart = family.samples[k].y - centre;
  return std::fabs(apart) >= kReferenceZ * scatter * std::sqrt(1.0 + median_variance(twins.size())) &&
         std::fabs(std::expm1(apart)) >= kOutlierShare;
}

// The sample of family f the others disagree with most, if it is an outlier.
std::optional<OutlierTest> most_deviant_in(const std::vector<Family>& families, std::size_t f) {
  const auto& family = families[f];
  // A level needs two others to say which one is off; an envelope three (two fix a line, and nothing
  // checks it).
  if (family.samples.size() < (family.envelope ? 4u : 3u)) return std::nullopt;
  std::optional<OutlierTest> best;
  for (std::size_t k = 0; k < family.samples.size(); ++k) {
    const auto& s = family.samples[k];
    const auto p = predict(family, all_but(family, {k}), s.x);
    const double deviation = std::expm1(s.y - p.y);
    if (std::fabs(deviation) < kOutlierShare) continue;
    const double scatter = scatter_without(families, f, k);
    const double z = (s.y - p.y) / (scatter * std::sqrt(1.0 + p.variance));
    double replicates = 0.0;
    if (std::fabs(z) < kOutlierZ || !apart_from_replicates(family, k, scatter, replicates)) continue;
    if (best && std::fabs(best->robust_z) >= std::fabs(z)) continue;
    best =
        OutlierTest{s.index, "", family.feature, s.value, replicates, std::exp(p.y), deviation, z, scatter};
  }
  return best;
}

// The one test, over both features, that the others disagree with most, if it is an outlier.
std::optional<OutlierTest> most_deviant(const Dataset& dataset, const std::vector<AnalysedTest>& analysed,
                                        const std::vector<std::size_t>& skip) {
  std::optional<OutlierTest> best;
  for (const std::string feature : {"peak", "stiffness"}) {
    const auto families = families_of(dataset, analysed, feature, skip);
    for (std::size_t f = 0; f < families.size(); ++f) {
      const auto candidate = most_deviant_in(families, f);
      if (candidate && (!best || std::fabs(candidate->robust_z) > std::fabs(best->robust_z)))
        best = candidate;
    }
  }
  if (best) best->test_id = dataset.tests[best->index].id();
  return best;
}

}  // namespace

std::vector<OutlierTest> find_outliers(const Dataset& dataset, const std::vector<AnalysedTest>& analysed) {
  // One at a time, worst first, each judged without those already named: a second defective specimen
  // is then judged against sound ones only.
  const std::size_t limit = std::max<std::size_t>(1, dataset.tests.size() / kTestsPerOutlier);
  std::vector<OutlierTest> found;
  std::vector<std::size_t> named;
  while (found.size() < limit) {
    auto outlier = most_deviant(dataset, analysed, named);
    if (!outlier) break;
    named.push_back(outlier->index);
    found.push_back(std::move(*outlier));
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return found;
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
