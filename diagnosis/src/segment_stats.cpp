#include "bondlab/diagnosis/segment_stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

namespace bondlab::diagnosis {

namespace cl = bondlab::contactlaw;

namespace {

// Residual shape of one test over one branch: Legendre coefficients (mean, trend, curvature) of the
// normalised residual over the branch's samples.
using Shape = std::array<double, 3>;

Shape shape_of(const std::vector<double>& r, std::size_t begin, std::size_t end, double sigma) {
  Shape c{0.0, 0.0, 0.0};
  Shape norm{0.0, 0.0, 0.0};
  const std::size_t n = end - begin;
  for (std::size_t i = begin; i < end; ++i) {
    if (!std::isfinite(r[i])) continue;
    const double x = n > 1 ? 2.0 * static_cast<double>(i - begin) / static_cast<double>(n - 1) - 1.0 : 0.0;
    const Shape p{1.0, x, 0.5 * (3.0 * x * x - 1.0)};
    for (std::size_t j = 0; j < 3; ++j) {
      c[j] += r[i] / sigma * p[j];
      norm[j] += p[j] * p[j];
    }
  }
  for (std::size_t j = 0; j < 3; ++j) c[j] = norm[j] > 0.0 ? c[j] / norm[j] : 0.0;
  return c;
}

int sign_class(double f_n) { return f_n > 0.0 ? 1 : (f_n < 0.0 ? -1 : 0); }

struct Piece {  // one test's part of a segment
  std::size_t test = 0;
  std::size_t begin = 0, end = 0;
  Shape shape{};
};

struct Accumulator {
  SegmentStats stats;
  std::vector<Piece> pieces;
  double sum_r = 0.0, sum_r2 = 0.0, sum_z2 = 0.0, sum_s2 = 0.0;
  double runs = 0.0, runs_mean = 0.0, runs_var = 0.0;
};

double rounded(double f_n) { return std::round(f_n); }  // replicates share F_n to the newton

}  // namespace

namespace {

using GroupKey = std::tuple<int, double, cl::CurveBranch>;  // test kind, F_n, branch
using ClassKey = std::tuple<int, int, cl::CurveBranch>;     // test kind, sign of F_n, branch

// Test t's samples over one branch into its segment: the sums of the misfit, and the runs of the
// residual's signs against those expected of noise (Wald–Wolfowitz).
void accumulate_branch(Accumulator& acc, std::size_t t, const std::vector<double>& r,
                       const calibration::IndexRange& range, double s) {
  std::size_t positive = 0, negative = 0, runs = 0;
  int previous = 0;
  for (std::size_t i = range.begin; i < range.end; ++i) {
    if (!std::isfinite(r[i])) continue;  // left out of the comparison (between two branches)
    acc.sum_r += r[i];
    acc.sum_r2 += r[i] * r[i];
    acc.sum_z2 += (r[i] / s) * (r[i] / s);
    acc.sum_s2 += s * s;
    acc.stats.n += 1;
    const int sign = r[i] > 0.0 ? 1 : (r[i] < 0.0 ? -1 : 0);
    if (sign == 0) continue;
    (sign > 0 ? positive : negative) += 1;
    if (sign != previous) ++runs;
    previous = sign;
  }
  const double n = static_cast<double>(positive + negative);
  if (positive > 0 && negative > 0 && n > 2.0) {
    const double mean = 2.0 * static_cast<double>(positive * negative) / n + 1.0;
    acc.runs += static_cast<double>(runs);
    acc.runs_mean += mean;
    acc.runs_var += (mean - 1.0) * (mean - 2.0) / (n - 1.0);
  } else if (n > 2.0) {
    // Every residual has the same sign: one run where ~n/2 were expected.
    acc.runs += 1.0;
    acc.runs_mean += n / 2.0 + 1.0;
    acc.runs_var += n / 4.0;
  }
  acc.pieces.push_back({t, range.begin, range.end, shape_of(r, range.begin, range.end, s)});
}

std::map<GroupKey, Accumulator> accumulate_segments(const calibration::Dataset& dataset,
                                                    const std::vector<calibration::AnalysedTest>& analysed,
                                                    const std::vector<std::vector<double>>& residuals,
                                                    const std::vector<double>& sigma) {
  std::map<GroupKey, Accumulator> groups;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const double s = sigma[t] > 0.0 ? sigma[t] : 1.0;
    for (const auto& branch : analysed[t].segments.branches()) {
      if (branch.range.empty()) continue;
      auto& acc = groups[GroupKey{test.kind(), rounded(test.normal_force()), branch.kind}];
      acc.stats.test_type = test.type();
      acc.stats.moment = test.is_moment();
      acc.stats.normal_force = rounded(test.normal_force());
      acc.stats.branch = branch.kind;
      acc.stats.tests += 1;
      acc.stats.test_indices.push_back(t);
      accumulate_branch(acc, t, residuals[t], branch.range, s);
    }
  }
  return groups;
}

ClassKey class_of(const GroupKey& key) {
  return {std::get<0>(key), sign_class(std::get<1>(key)), std::get<2>(key)};
}

// Shape agreement of a segment across the specimens of its class; the segment's own mean shape must
// point the same way as the class's on the coefficient that agrees best.
void judge_consistency(SegmentStats& s, const Accumulator& acc, const std::vector<const Piece*>& members,
                       const SegmentThresholds& thresholds) {
  Shape own{0.0, 0.0, 0.0};
  for (const auto& piece : acc.pieces) {
    for (std::size_t j = 0; j < 3; ++j) own[j] += piece.shape[j] / static_cast<double>(acc.pieces.size());
  }
  const std::size_t T = members.size();
  if (T >= 3) {
    double best_t = 0.0;
    for (std::size_t j = 0; j < 3; ++j) {
      double mean = 0.0;
      for (const auto* piece : members) mean += piece->shape[j];
      mean /= static_cast<double>(T);
      double var = 0.0;
      for (const auto* piece : members) var += (piece->shape[j] - mean) * (piece->shape[j] - mean);
      var /= static_cast<double>(T - 1);
      const double sem = std::sqrt(var / static_cast<double>(T));
      const double t = sem > 0.0 ? mean / sem : (mean != 0.0 ? 1e6 * (mean > 0 ? 1.0 : -1.0) : 0.0);
      if (std::fabs(t) > std::fabs(best_t) && own[j] * mean > 0.0) best_t = t;
    }
    s.consistency_t = std::fabs(best_t);
    s.consistent = s.consistency_t >= thresholds.min_consistency_t;
  } else if (T == 2) {
    // Two specimens: they must agree in sign and roughly in size on the dominant coefficient.
    std::size_t j = 0;
    for (std::size_t k = 1; k < 3; ++k) {
      if (std::fabs(own[k]) > std::fabs(own[j])) j = k;
    }
    const double a = members[0]->shape[j];
    const double b = members[1]->shape[j];
    s.consistent =
        a * b > 0.0 && std::min(std::fabs(a), std::fabs(b)) >= 0.3 * std::max(std::fabs(a), std::fabs(b));
    s.consistency_t = s.consistent ? thresholds.min_consistency_t : 0.0;
  } else {
    // A single specimen of its kind: the fit already adapted the parameters it alone determines,
    // so what remains is the shape; nothing to compare it with.
    s.consistent = true;
    s.consistency_t = 0.0;
  }
}

}  // namespace

std::vector<SegmentStats> segment_statistics(const calibration::Dataset& dataset,
                                             const std::vector<calibration::AnalysedTest>& analysed,
                                             const std::vector<std::vector<double>>& residuals,
                                             const std::vector<double>& sigma,
                                             const SegmentThresholds& thresholds) {
  auto groups = accumulate_segments(dataset, analysed, residuals, sigma);

  // Consistency classes: type × branch × sign of F_n, over every specimen in them.
  std::map<ClassKey, std::vector<const Piece*>> classes;
  for (const auto& [key, acc] : groups) {
    for (const auto& piece : acc.pieces) classes[class_of(key)].push_back(&piece);
  }

  std::vector<SegmentStats> out;
  for (auto& [key, acc] : groups) {
    auto& s = acc.stats;
    if (s.n == 0) continue;  // every sample of it was left out
    const double n = static_cast<double>(s.n);
    s.rmse = std::sqrt(acc.sum_r2 / n);
    s.bias = acc.sum_r / n;
    s.noise = std::sqrt(acc.sum_s2 / n);
    s.mean_square = acc.sum_z2 / n;
    s.runs_z = acc.runs_var > 0.0 ? (acc.runs - acc.runs_mean) / std::sqrt(acc.runs_var) : 0.0;
    judge_consistency(s, acc, classes[class_of(key)], thresholds);
    s.systematic = s.rmse_in_noise() >= thresholds.min_rmse_in_noise && s.runs_z <= thresholds.max_runs_z &&
                   s.consistent;
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(),
            [](const SegmentStats& a, const SegmentStats& b) { return a.excess() > b.excess(); });
  return out;
}

std::vector<SegmentStats> envelope_statistics(const calibration::Dataset& dataset,
                                              const std::vector<calibration::AnalysedTest>& analysed,
                                              const std::vector<double>& model_peaks, double peak_scatter,
                                              const SegmentThresholds& thresholds) {
  struct Sums {
    SegmentStats stats;
    double sum_r = 0.0, sum_r2 = 0.0, sum_z2 = 0.0, sum_s2 = 0.0;
  };
  std::map<double, Sums> levels;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const auto& f = analysed[t].features;
    if (test.type() != cl::TestType::shear || !f.has_peak || t >= model_peaks.size() ||
        !std::isfinite(model_peaks[t]))
      continue;
    const double scale =
        std::hypot(std::max(peak_scatter, thresholds.min_envelope_scatter) * model_peaks[t], f.peak_stderr);
    if (!(scale > 0.0)) continue;
    const double r = f.peak_force - model_peaks[t];
    auto& level = levels[rounded(test.normal_force())];
    level.stats.test_type = cl::TestType::shear;
    level.stats.normal_force = rounded(test.normal_force());
    level.stats.branch = cl::CurveBranch::envelope_peak;
    level.stats.n += 1;
    level.stats.tests += 1;
    level.stats.test_indices.push_back(t);
    level.sum_r += r;
    level.sum_r2 += r * r;
    level.sum_z2 += (r / scale) * (r / scale);
    level.sum_s2 += scale * scale;
  }
  std::vector<SegmentStats> out;
  for (auto& [f_n, level] : levels) {
    auto& s = level.stats;
    const double n = static_cast<double>(s.n);
    s.rmse = std::sqrt(level.sum_r2 / n);
    s.bias = level.sum_r / n;
    s.noise = std::sqrt(level.sum_s2 / n);
    s.mean_square = level.sum_z2 / n;
    s.consistent = std::fabs(s.bias) >= thresholds.min_envelope_agreement * s.rmse;
    s.consistency_t = s.rmse > 0.0 ? std::fabs(s.bias) / s.rmse : 0.0;
    s.systematic = s.rmse_in_noise() >= thresholds.min_envelope_z && s.consistent;
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> describe_envelope_pattern(const std::vector<SegmentStats>& segments) {
  std::vector<const SegmentStats*> levels;
  for (const auto& s : segments) {
    if (s.branch == cl::CurveBranch::envelope_peak) levels.push_back(&s);
  }
  std::sort(levels.begin(), levels.end(), [](auto* a, auto* b) { return a->normal_force < b->normal_force; });
  std::vector<std::string> patterns;
  auto kn = [](double f) { return fmt::format("{:g} kN", f / 1e3); };
  for (const int side : {-1, 1}) {
    auto flagged = [&](const SegmentStats* s) { return s->systematic && (s->bias > 0.0 ? 1 : -1) == side; };
    std::vector<double> where;
    for (const auto* s : levels) {
      if (flagged(s)) where.push_back(s->normal_force);
    }
    if (where.empty()) continue;
    const std::string relation = side < 0 ? "falls below" : "rises above";
    // Every level from some F_n up is flagged on this side: "above F_n = X", X the last one that is not.
    std::size_t first = levels.size();
    while (first > 0 && flagged(levels[first - 1])) --first;
    if (first < levels.size() && levels.size() - first == where.size() && first > 0) {
      patterns.push_back("the peak shear strength " + relation +
                         " the law above F_n = " + kn(levels[first - 1]->normal_force) + " (flagged at " +
                         std::to_string(where.size()) + " of " + std::to_string(levels.size()) +
                         " normal forces)");
      continue;
    }
    std::string list;
    for (const double f : where) list += (list.empty() ? "" : ", ") + kn(f);
    patterns.push_back("the peak shear strength " + relation + " the law at F_n = " + list);
  }
  return patterns;
}

namespace {
// A shear_torsion test has two curves, its shear force and its moment: the moment's segments say so.
const char* channel_suffix(const SegmentStats& s) {
  return s.moment && s.test_type == cl::TestType::shear_torsion ? ":moment" : "";
}
}  // namespace

std::string segment_label(const SegmentStats& s) {
  return fmt::format("{}{}/{}/F_n={:g}kN", cl::to_string(s.test_type), channel_suffix(s),
                     cl::to_string(s.branch), s.normal_force / 1e3);
}

std::string describe(const SegmentStats& s) {
  const bool above = s.bias > 0.0;  // measured above the model
  std::string what;
  using B = cl::CurveBranch;
  const B b = s.branch;
  switch (s.test_type) {
    case cl::TestType::shear:
      if (b == B::envelope_peak)
        what = above ? "the measured peak strengths lie above the law's envelope"
                     : "the measured peak strengths lie below the law's envelope";
      else if (b == B::pre_peak)
        what = above ? "the measured branch is stiffer than the model's"
                     : "the measured branch is softer than the model's (it bends over or starts late)";
      else if (b == B::peak)
        what = above ? "the measured peak is above the model's strength"
                     : "the measured peak is below the model's strength";
      else if (b == B::post_peak)
        what = above ? "the model drops to the residual too early"
                     : "the model stays above the measured force after the peak";
      else if (b == B::residual)
        what = above ? "the measured residual plateau lies above the model's"
                     : "the measured residual plateau lies below the model's";
      break;
    case cl::TestType::tension:
      if (b == B::pre_peak)
        what = above ? "the measured tension branch is stiffer than the model's"
                     : "the measured tension branch is softer than the model's";
      else if (b == B::post_peak || b == B::residual)
        what = above ? "the measured force persists after the tensile peak; the model drops at once"
                     : "the model carries force the specimen no longer does";
      else
        what = above ? "the measured tensile peak is above the model's"
                     : "the measured tensile peak is below the model's";
      break;
    case cl::TestType::compression:
      if (b == B::post_crush)
        what = above ? "after crushing the measured force rises faster than the model's"
                     : "after crushing the measured force falls behind the model's (stiffness drop)";
      else
        what = above ? "the measured elastic branch is stiffer than the model's"
                     : "the measured elastic branch is softer than the model's";
      break;
    case cl::TestType::torsion:
    case cl::TestType::shear_torsion: {
      const char* quantity = s.moment ? "moment" : "shear force";
      if (b == B::pre_peak)
        what = std::string("the measured ") + quantity +
               (above ? " rises more steeply than the model's" : " rises less steeply than the model's");
      else if (b == B::peak)
        what = std::string("the measured peak ") + quantity +
               (above ? " is above the model's" : " is below the model's");
      else if (b == B::post_peak || b == B::residual)
        what =
            above ? std::string("the measured ") + quantity + " persists after the peak; the model's is lower"
                  : std::string("the model carries ") + quantity + " the specimen no longer does";
      else
        what = std::string("the measured ") + quantity +
               (above ? " lies above the model's" : " lies below the model's");
      break;
    }
  }
  if (std::fabs(s.bias) < 0.3 * s.rmse && b != B::envelope_peak)
    what = "the misfit changes sign along the branch (wrong shape, not a level)";
  const char* unit = s.moment ? "N*m" : "N";
  return fmt::format("{}{}, {}, F_n = {:g} kN: {} (rmse {:.4g} {} = {:.1f} σ, bias {:+.4g} {}, {} test{})",
                     cl::to_string(s.test_type), channel_suffix(s), cl::to_string(s.branch),
                     s.normal_force / 1e3, what, s.rmse, unit, s.rmse_in_noise(), s.bias, unit, s.tests,
                     s.tests == 1 ? "" : "s");
}

std::vector<std::string> describe_patterns(const std::vector<SegmentStats>& segments) {
  std::vector<std::string> patterns;
  std::map<std::pair<int, cl::CurveBranch>, std::vector<const SegmentStats*>> by_branch;
  for (const auto& s : segments) {
    if (s.branch == cl::CurveBranch::envelope_peak) continue;  // describe_envelope_pattern speaks for those
    by_branch[{2 * static_cast<int>(s.test_type) + (s.moment ? 1 : 0), s.branch}].push_back(&s);
  }
  for (auto& [key, list] : by_branch) {
    std::vector<const SegmentStats*> positive;
    for (const auto* s : list) {
      if (s->normal_force > 0.0) positive.push_back(s);
    }
    std::sort(positive.begin(), positive.end(),
              [](auto* a, auto* b) { return a->normal_force < b->normal_force; });
    const std::string where = std::string(cl::to_string(list.front()->test_type)) +
                              channel_suffix(*list.front()) + ", " + std::string(cl::to_string(key.second));
    if (positive.size() >= 2 && std::all_of(positive.begin(), positive.end(), [&](auto* s) {
          return s->systematic && (s->bias > 0.0) == (positive.front()->bias > 0.0);
        })) {
      patterns.push_back(where + ", every F_n > 0: the model is " +
                         (positive.front()->bias > 0.0 ? "below" : "above") + " the measurements");
    }
    if (positive.size() >= 3) {
      // Does the error grow with F_n? Pearson correlation of rmse with F_n.
      double mf = 0.0, me = 0.0;
      for (const auto* s : positive) {
        mf += s->normal_force;
        me += s->rmse;
      }
      mf /= static_cast<double>(positive.size());
      me /= static_cast<double>(positive.size());
      double sfe = 0.0, sff = 0.0, see = 0.0;
      for (const auto* s : positive) {
        sfe += (s->normal_force - mf) * (s->rmse - me);
        sff += (s->normal_force - mf) * (s->normal_force - mf);
        see += (s->rmse - me) * (s->rmse - me);
      }
      const double r = sff > 0.0 && see > 0.0 ? sfe / std::sqrt(sff * see) : 0.0;
      const bool any_flagged =
          std::any_of(positive.begin(), positive.end(), [](auto* s) { return s->systematic; });
      if (any_flagged && std::fabs(r) >= 0.9) {
        patterns.push_back(where + ": the error " + (r > 0 ? "grows" : "shrinks") +
                           " with F_n (r = " + std::to_string(r).substr(0, 5) + ")");
      }
    }
  }
  return patterns;
}

}  // namespace bondlab::diagnosis
