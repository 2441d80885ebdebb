#include "bondlab/specimen/misfit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bondlab::specimen {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The resolution floor of the noise, relative to the curve's peak q and range of ε_v.
constexpr double kFloorFraction = 0.005;
constexpr double kFloorVolumetric = 1e-6;  // [−] when the measured ε_v does not move at all

// How far every replicate reaches (campaign::series_reach; −∞ without replicates).
double shortest_reach(const CurveSet& model) {
  double reach = model.replicates.empty() ? -std::numeric_limits<double>::infinity()
                                          : std::numeric_limits<double>::infinity();
  for (const auto& series : model.replicates) reach = std::min(reach, campaign::series_reach(series));
  return reach;
}

// Per measured point: the replicates' values, or none beyond the shortest replicate.
std::vector<std::vector<double>> replicate_values(const campaign::MeasuredCurve& measured,
                                                  const CurveSet& model, bool volumetric) {
  const double reach = shortest_reach(model);
  std::vector<std::vector<double>> out(measured.axial_strain.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double e = measured.axial_strain[k];
    if (e > reach) continue;
    for (const auto& series : model.replicates) out[k].push_back(campaign::series_at(series, e, volumetric));
  }
  return out;
}

// Measurement noise from second differences: for a smooth curve sampled densely they are noise.
double second_difference_sd(const std::vector<double>& y) {
  if (y.size() < 5) return 0.0;
  double sum = 0.0;
  for (std::size_t k = 1; k + 1 < y.size(); ++k) {
    const double d = y[k - 1] - 2.0 * y[k] + y[k + 1];
    sum += d * d;
  }
  return std::sqrt(sum / (6.0 * static_cast<double>(y.size() - 2)));  // Var(d) = 6 σ² for white noise
}

double sample_variance(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double mean = 0.0;
  for (const double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double sum = 0.0;
  for (const double x : v) sum += (x - mean) * (x - mean);
  return sum / static_cast<double>(v.size() - 1);
}

double mean_of(const std::vector<double>& v) {
  double sum = 0.0;
  for (const double x : v) sum += x;
  return v.empty() ? kNaN : sum / static_cast<double>(v.size());
}

}  // namespace

const NoiseTerm* NoiseModel::find(double sigma3, campaign::TriaxialSegment segment) const {
  for (const auto& t : terms)
    if (t.segment == segment && std::fabs(t.sigma3 - sigma3) <= 1e-9 * std::fabs(sigma3)) return &t;
  return nullptr;
}

std::vector<double> mean_curve(const campaign::MeasuredCurve& measured, const CurveSet& model,
                               bool volumetric) {
  std::vector<double> out;
  for (const auto& values : replicate_values(measured, model, volumetric)) out.push_back(mean_of(values));
  return out;
}

NoiseModel estimate_noise(const std::vector<campaign::MeasuredCurve>& measured,
                          const std::vector<CurveSet>& start, double residual_window) {
  NoiseModel noise;
  noise.replicates = start.empty() ? 0 : start.front().replicates.size();
  const double r = static_cast<double>(std::max<std::size_t>(noise.replicates, 1));
  for (std::size_t c = 0; c < measured.size(); ++c) {
    const auto& curve = measured[c];
    const auto segments = campaign::measured_segments(curve, residual_window);
    const auto q = replicate_values(curve, start.at(c), false),
               ev = replicate_values(curve, start.at(c), true);
    const double peak = *std::max_element(curve.q.begin(), curve.q.end());
    const auto [ev_min, ev_max] =
        std::minmax_element(curve.volumetric_strain.begin(), curve.volumetric_strain.end());
    const double meas_q = second_difference_sd(curve.q),
                 meas_ev = second_difference_sd(curve.volumetric_strain);
    for (const auto s : campaign::kCurveSegments) {
      std::vector<double> var_q, var_ev;
      for (std::size_t k = 0; k < segments.size(); ++k) {
        if (segments[k] != s || q[k].empty()) continue;
        var_q.push_back(sample_variance(q[k]));
        var_ev.push_back(sample_variance(ev[k]));
      }
      if (var_q.empty()) continue;
      NoiseTerm t;
      t.sigma3 = curve.sigma3;
      t.segment = s;
      t.replicate_q = std::sqrt(mean_of(var_q));
      t.replicate_volumetric = std::sqrt(mean_of(var_ev));
      t.measurement_q = meas_q;
      t.measurement_volumetric = meas_ev;
      t.floor_q = kFloorFraction * std::fabs(peak);
      t.floor_volumetric = std::max(kFloorFraction * (*ev_max - *ev_min), kFloorVolumetric);
      const auto total = [r](double rep, double meas, double floor) {
        return std::sqrt(rep * rep * (1.0 + 1.0 / r) + meas * meas + floor * floor);
      };
      t.total_q = total(t.replicate_q, t.measurement_q, t.floor_q);
      t.total_volumetric = total(t.replicate_volumetric, t.measurement_volumetric, t.floor_volumetric);
      noise.terms.push_back(t);
    }
  }
  return noise;
}

Misfit misfit(const std::vector<campaign::MeasuredCurve>& measured, const std::vector<CurveSet>& model,
              const NoiseModel& noise, double residual_window) {
  Misfit out;
  for (std::size_t c = 0; c < measured.size(); ++c) {
    const auto& curve = measured[c];
    const auto segments = campaign::measured_segments(curve, residual_window);
    const auto q = mean_curve(curve, model.at(c), false), ev = mean_curve(curve, model.at(c), true);
    SegmentMisfit all{curve.sigma3, campaign::TriaxialSegment::all, 0, 0.0, 0.0, kNaN, kNaN};
    for (const auto s : campaign::kCurveSegments) {
      SegmentMisfit m{curve.sigma3, s, 0, 0.0, 0.0, 0.0, 0.0};
      for (std::size_t k = 0; k < segments.size(); ++k) {
        if (segments[k] != s || std::isnan(q[k])) continue;
        const double dq = q[k] - curve.q[k], dv = ev[k] - curve.volumetric_strain[k];
        m.points += 1;
        m.rmse_q += dq * dq;
        m.rmse_volumetric += dv * dv;
      }
      if (m.points == 0) continue;
      all.points += m.points;
      all.rmse_q += m.rmse_q;
      all.rmse_volumetric += m.rmse_volumetric;
      const double n = static_cast<double>(m.points);
      m.rmse_q = std::sqrt(m.rmse_q / n);
      m.rmse_volumetric = std::sqrt(m.rmse_volumetric / n);
      if (const auto* t = noise.find(curve.sigma3, m.segment)) {
        m.z2_q = m.rmse_q * m.rmse_q / (t->total_q * t->total_q);
        m.z2_volumetric = m.rmse_volumetric * m.rmse_volumetric / (t->total_volumetric * t->total_volumetric);
        out.objective += m.z2_q + m.z2_volumetric;
        out.terms += 2;
      } else {
        m.z2_q = m.z2_volumetric = kNaN;  // no noise estimate for a segment the start point did not reach
      }
      out.segments.push_back(m);
    }
    if (all.points > 0) {
      all.rmse_q = std::sqrt(all.rmse_q / static_cast<double>(all.points));
      all.rmse_volumetric = std::sqrt(all.rmse_volumetric / static_cast<double>(all.points));
    } else {
      all.rmse_q = all.rmse_volumetric = kNaN;
    }
    out.segments.push_back(all);
  }
  return out;
}

}  // namespace bondlab::specimen
