#include "bondlab/contactlaw/rod_test.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/paper_values.hpp"

namespace bondlab::contactlaw {

namespace detail {
void check_spec(const RodTestSpec& spec) {
  if (has_rotation(spec.type)) {
    throw std::invalid_argument("rod test " + spec.test_id + ": " + std::string(to_string(spec.type)) +
                                " tests rotate the contact: run them as a loading path (rodtest --path)");
  }
  if (!(spec.max_displacement > 0.0) || !std::isfinite(spec.max_displacement)) {
    throw std::invalid_argument("rod test " + spec.test_id + ": the maximum displacement must be positive");
  }
  if (!(spec.increment > 0.0) || spec.increment > spec.max_displacement) {
    throw std::invalid_argument(
        "rod test " + spec.test_id +
        ": the increment must be positive and no larger than the maximum displacement");
  }
  if (spec.max_displacement / spec.increment > 1e7) {
    throw std::invalid_argument("rod test " + spec.test_id + ": more than 1e7 increments requested");
  }
  if (!std::isfinite(spec.normal_force)) {
    throw std::invalid_argument("rod test " + spec.test_id + ": the normal force must be finite");
  }
}
}  // namespace detail

namespace {

// Least-squares slope with intercept over samples [0, end).
double fitted_slope(const RodCurve& curve, std::size_t end) {
  if (end < 2) return 0.0;
  double mean_u = 0.0;
  double mean_f = 0.0;
  for (std::size_t i = 0; i < end; ++i) {
    mean_u += curve.displacement[i];
    mean_f += curve.force[i];
  }
  mean_u /= static_cast<double>(end);
  mean_f /= static_cast<double>(end);
  double suu = 0.0;
  double suf = 0.0;
  for (std::size_t i = 0; i < end; ++i) {
    const double du = curve.displacement[i] - mean_u;
    suu += du * du;
    suf += du * (curve.force[i] - mean_f);
  }
  return suu > 0.0 ? suf / suu : 0.0;
}

RodTestSummary summarize_with_peak(const RodCurve& curve, std::size_t peak_index) {
  RodTestSummary summary;
  summary.test_id = curve.test_id;
  summary.type = curve.type;
  summary.normal_force = curve.normal_force;
  if (curve.force.empty()) return summary;
  summary.peak_force = curve.force[peak_index];
  summary.peak_displacement = curve.displacement[peak_index];
  // Initial stiffness: the samples up to half the peak force, or the secant to the peak when
  // there are too few of them (a coarse measured curve).
  std::size_t end = 0;
  const double force_offset = curve.force.front();
  while (end <= peak_index && std::fabs(curve.force[end] - force_offset) <=
                                  0.5 * std::fabs(summary.peak_force - force_offset) + 1e-12) {
    ++end;
  }
  if (end >= 3) {
    summary.stiffness = fitted_slope(curve, end);
  } else if (summary.peak_displacement > curve.displacement.front()) {
    summary.stiffness =
        (summary.peak_force - force_offset) / (summary.peak_displacement - curve.displacement.front());
  }
  // Residual: median over the last 10 % of the displacement range after the peak.
  const double u_end = curve.displacement.back();
  const double u_from = summary.peak_displacement + 0.9 * (u_end - summary.peak_displacement);
  std::vector<double> tail;
  for (std::size_t i = peak_index + 1; i < curve.force.size(); ++i) {
    if (curve.displacement[i] >= u_from) tail.push_back(curve.force[i]);
  }
  if (tail.empty()) {
    summary.residual_force = curve.force.back();
  } else {
    const auto middle = tail.begin() + static_cast<std::ptrdiff_t>(tail.size() / 2);
    std::nth_element(tail.begin(), middle, tail.end());
    summary.residual_force = *middle;
    if (tail.size() % 2 == 0) {
      const double below = *std::max_element(tail.begin(), middle);
      summary.residual_force = 0.5 * (summary.residual_force + below);
    }
  }
  return summary;
}

}  // namespace

RodTestSummary summarize(const RodCurve& curve) {
  if (curve.force.empty()) return summarize_with_peak(curve, 0);
  const auto peak = std::max_element(curve.force.begin(), curve.force.end());
  return summarize_with_peak(curve, static_cast<std::size_t>(peak - curve.force.begin()));
}

RodTestSummary summarize(const RodTestRun& run) {
  // The first loss of the bond is the failure; its force is the strength the test measured.
  for (const auto& change : run.changes) {
    if (change.from == BondStatus::intact) {
      auto summary = summarize_with_peak(run.curve, change.sample);
      summary.failure = change.to;
      return summary;
    }
  }
  return summarize(run.curve);
}

std::vector<RodTestSpec> paper_suite(const BondParameters& p, int samples) {
  if (samples < 10) throw std::invalid_argument("a rod test needs at least 10 increments");
  const double n = static_cast<double>(samples);
  std::vector<RodTestSpec> suite;
  // Tension: to three times the failure opening (a fixed 50 µm for a law without bond).
  const double tension_max = p.R_tb > 0.0 ? 3.0 * p.R_tb / p.k_t : 50e-6;
  suite.push_back({"T1", TestType::tension, 0.0, tension_max, tension_max / n});
  // Compression: past crushing by 60 %, or to the paper's crushing force if the law never crushes.
  const double crush_force = std::isfinite(p.R_cb) ? p.R_cb : paper::rod_R_c;
  const double compression_max = 1.6 * crush_force / p.k_c;
  suite.push_back({"C1", TestType::compression, 0.0, compression_max, compression_max / n});
  // Shear: four times the largest elastic slip to the peak, so the residual plateau is long.
  const double largest_peak = peak_shear_strength(p, paper::rod_shear_normal_forces.back());
  const double shear_max = 4.0 * std::max(largest_peak, 1.0) / p.k_s;
  int index = 1;
  for (const double f_n : paper::rod_shear_normal_forces) {
    suite.push_back({"S" + std::to_string(index++), TestType::shear, f_n, shear_max, shear_max / n});
  }
  return suite;
}

RodTestSpec single_test_spec(const BondParameters& p, const SingleTestRequest& request, int samples) {
  if (request.normal_force && request.type != TestType::shear)
    throw InputError("--normal-force applies to shear tests only");
  const auto suite = paper_suite(p, samples);
  auto spec =
      *std::find_if(suite.begin(), suite.end(), [&](const auto& s) { return s.type == request.type; });
  const auto name = to_string(request.type);
  spec.test_id = std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])))) + "1";
  spec.normal_force = request.type == TestType::shear ? request.normal_force.value_or(0.0) : 0.0;
  if (request.max_displacement) spec.max_displacement = *request.max_displacement;
  spec.increment = request.increment.value_or(spec.max_displacement / samples);
  return spec;
}

}  // namespace bondlab::contactlaw
