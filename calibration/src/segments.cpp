#include "bondlab/calibration/segments.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "bondlab/calibration/noise.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

std::vector<Branch> CurveSegments::branches() const {
  std::vector<Branch> out;
  using B = cl::CurveBranch;
  const std::array<Branch, 6> all{Branch{B::pre_peak, pre_peak},   Branch{B::peak, peak},
                                  Branch{B::post_peak, post_peak}, Branch{B::residual, residual},
                                  Branch{B::elastic, elastic},     Branch{B::post_crush, post_crush}};
  for (const auto& branch : all) {
    if (!branch.range.empty()) out.push_back(branch);
  }
  return out;
}

std::optional<cl::CurveBranch> CurveSegments::branch_at(std::size_t i) const {
  for (const auto& branch : branches()) {
    if (branch.range.contains(i)) return branch.kind;
  }
  return std::nullopt;
}

namespace {

// Running median over 5 samples (fewer at the ends): robust to single noisy samples, and unlike a
// mean it does not smear a brittle drop over its neighbours.
std::vector<double> running_median(const std::vector<double>& f) {
  std::vector<double> out(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const std::size_t lo = i >= 2 ? i - 2 : 0;
    const std::size_t hi = std::min(f.size(), i + 3);
    std::array<double, 5> window{};
    std::size_t count = 0;
    for (std::size_t j = lo; j < hi; ++j) window[count++] = f[j];
    // Insertion sort of at most five values (std::sort here trips a GCC 12 -Warray-bounds false positive).
    for (std::size_t a = 1; a < count; ++a) {
      for (std::size_t b = a; b > 0 && window[b - 1] > window[b]; --b) std::swap(window[b - 1], window[b]);
    }
    out[i] = count % 2 == 1 ? window[count / 2] : 0.5 * (window[count / 2 - 1] + window[count / 2]);
  }
  return out;
}

double median_of(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  const double upper = *middle;
  const double lower = *std::max_element(values.begin(), middle);
  return 0.5 * (lower + upper);
}

// Initial stiffness: least squares through the samples below 30 % of the maximum force (at least
// the first three), where crushing has certainly not begun. `last`: the last sample used; a
// non-positive denominator (no spread in u) gives nothing.
std::optional<double> initial_stiffness(const std::vector<double>& u, const std::vector<double>& smooth,
                                        std::size_t& last) {
  const std::size_t n = u.size();
  const double f_max = *std::max_element(smooth.begin(), smooth.end());
  last = 0;
  while (last + 1 < n && (smooth[last + 1] <= 0.3 * f_max || last + 1 < 3)) ++last;
  double su = 0, sf = 0, suu = 0, suf = 0;
  const double count = static_cast<double>(last + 1);
  for (std::size_t i = 0; i <= last; ++i) {
    su += u[i];
    sf += smooth[i];
    suu += u[i] * u[i];
    suf += u[i] * smooth[i];
  }
  const double denominator = count * suu - su * su;
  if (!(denominator > 0.0)) return std::nullopt;
  return (count * suf - su * sf) / denominator;
}

// Whether the local slope over samples [i, i + w) has softened below half the initial stiffness k,
// and by more than three standard errors of the local slope (σ/sqrt(Σ(u-ū)²)), so that heavy noise
// does not fake a knee.
bool softened_window(const std::vector<double>& u, const std::vector<double>& smooth, std::size_t i,
                     std::size_t w, double k, double noise) {
  double mean_u = 0, mean_f = 0;
  for (std::size_t j = i; j < i + w; ++j) {
    mean_u += u[j];
    mean_f += smooth[j];
  }
  mean_u /= static_cast<double>(w);
  mean_f /= static_cast<double>(w);
  double s_uu = 0, s_uf = 0;
  for (std::size_t j = i; j < i + w; ++j) {
    s_uu += (u[j] - mean_u) * (u[j] - mean_u);
    s_uf += (u[j] - mean_u) * (smooth[j] - mean_f);
  }
  if (!(s_uu > 0.0)) return false;
  const double local = s_uf / s_uu;
  return local < 0.5 * k && k - local > 3.0 * noise / std::sqrt(s_uu);
}

// The knee near sample i: the sample farthest above the chord from w samples before to 2w after
// (the curve is concave there).
std::size_t knee_near(const std::vector<double>& u, const std::vector<double>& smooth, std::size_t i,
                      std::size_t w) {
  const std::size_t n = u.size();
  const std::size_t lo = i >= w ? i - w : 0;
  const std::size_t hi = std::min(n - 1, i + 2 * w);
  const double chord = (smooth[hi] - smooth[lo]) / (u[hi] - u[lo]);
  std::size_t c = lo;
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t j = lo; j <= hi; ++j) {
    const double above = smooth[j] - (smooth[lo] + chord * (u[j] - u[lo]));
    if (above > best) {
      best = above;
      c = j;
    }
  }
  return c;
}

void analyse_compression(const cl::RodCurve& curve, const std::vector<double>& smooth, CurveSegments& s) {
  const auto& u = curve.displacement;
  const std::size_t n = u.size();
  s.elastic = {0, n};
  std::size_t last = 0;
  const auto initial = initial_stiffness(u, smooth, last);
  if (!initial) return;
  const double k = *initial;
  // Crushing is a sudden drop of the *local* slope (least squares over a window of w samples) below
  // half the initial stiffness, held over several windows. Comparing slopes rather than the
  // distance from the initial line keeps a slight global non-linearity from passing for crushing.
  // The window is a fixed share of the curve, not a fixed number of samples: on a densely logged
  // curve a window of a few dozen noisy samples spans a sliver of the loading, its slope is mostly
  // noise, and among thousands of windows a run of "softened" ones turns up by chance.
  const std::size_t w = std::max<std::size_t>(n / 30, 5);
  constexpr std::size_t kRun = 4;
  const auto maximum = [&] {
    return static_cast<std::size_t>(std::max_element(curve.force.begin(), curve.force.end()) -
                                    curve.force.begin());
  };
  if (!(k > 0.0) || n < last + 1 + w + kRun) {
    s.peak_index = maximum();
    return;
  }
  for (std::size_t i = last + 1; i + w + kRun <= n; ++i) {
    bool run = true;
    for (std::size_t j = i; j < i + kRun && run; ++j) run = softened_window(u, smooth, j, w, k, s.noise);
    if (!run) continue;
    const std::size_t c = knee_near(u, smooth, i, w);
    if (c == 0 || c + 1 >= n) break;
    s.elastic = {0, c + 1};
    s.post_crush = {c + 1, n};
    s.peak_index = c;
    s.has_peak = true;
    return;
  }
  s.peak_index = maximum();
}

void analyse_peaked(const cl::RodCurve& curve, const std::vector<double>& smooth, CurveSegments& s) {
  const auto& f = curve.force;
  const std::size_t n = f.size();
  const auto smooth_max =
      static_cast<std::size_t>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  // The raw maximum near the smoothed one: the median lags a brittle peak by up to two samples.
  std::size_t p = smooth_max;
  for (std::size_t j = (smooth_max >= 3 ? smooth_max - 3 : 0); j < std::min(n, smooth_max + 4); ++j) {
    if (f[j] > f[p]) p = j;
  }
  const double peak = f[p];
  const std::size_t tail = std::max<std::size_t>(3, n / 10);
  const double level = median_of(
      std::vector<double>(smooth.end() - static_cast<std::ptrdiff_t>(std::min(tail, n)), smooth.end()));
  const double drop = peak - level;
  s.peak_index = p;
  const double significant = std::max(5.0 * s.noise, 0.02 * std::fabs(peak));
  if (p + 1 >= n || !(drop > significant)) {
    // No failure on the curve (still rising, or flat): all of it is the pre-peak branch.
    s.pre_peak = {0, n};
    s.peak_index = p;
    return;
  }
  s.has_peak = true;
  // A brittle failure is located by its drop, not by the largest sample: under noise the largest of
  // the samples just before the drop is biased upwards, while the last sample before the drop is the
  // one at the failure. The drop is searched from the smoothed maximum up to where the smoothed
  // force has fallen halfway to the end level (plus the median's lag): on a densely logged curve the
  // force rises by much less than the noise per sample near the peak, so the smoothed maximum can
  // sit many samples before the drop, and a window of a fixed few samples would miss it.
  const double halfway = level + 0.5 * (smooth[smooth_max] - level);
  std::size_t fallen = smooth_max;
  while (fallen + 1 < n && smooth[fallen] > halfway) ++fallen;
  const std::size_t search_end = std::min(n, std::max(smooth_max + 4, fallen + 3));
  std::size_t d = p;
  for (std::size_t j = (smooth_max >= 3 ? smooth_max - 3 : 0); j + 1 < search_end; ++j) {
    if (f[j] - f[j + 1] > f[d] - f[std::min(d + 1, n - 1)]) d = j;
  }
  if (d + 1 < n && f[d] - f[d + 1] > 0.5 * (f[d] - level)) p = d;
  s.peak_index = p;
  s.brittle = f[p] - f[p + 1] > 0.5 * (f[p] - level);
  // Residual plateau: walk back from the end while the smoothed force stays within a band of the
  // end level.
  const double band = std::max(4.0 * s.noise, 0.02 * std::fabs(peak));
  std::size_t r = n;
  while (r > p + 1 && std::fabs(smooth[r - 1] - level) <= band) --r;
  if (n - r >= 3) {
    s.has_residual = true;
    s.residual = {r, n};
  } else {
    r = n;
  }
  // The peak: the peak sample and its neighbours within the noise of it (a rounded peak has several).
  const double top = f[p];
  const double near = std::max(3.0 * s.noise, 0.005 * std::fabs(top));
  std::size_t lo = p;
  while (lo > 0 && smooth[lo - 1] >= top - near && f[lo - 1] >= top - near) --lo;
  std::size_t hi = p + 1;
  if (!s.brittle) {
    while (hi < r && smooth[hi] >= top - near && f[hi] >= top - near) ++hi;
  }
  s.pre_peak = {0, lo};
  s.peak = {lo, hi};
  s.post_peak = {hi, r};
}

}  // namespace

CurveSegments analyse_curve(const cl::RodCurve& curve, double noise) {
  CurveSegments s;
  s.type = curve.type;
  s.noise = noise;
  if (curve.force.empty()) return s;
  const auto smooth = running_median(curve.force);
  if (curve.type == cl::TestType::compression) {
    analyse_compression(curve, smooth, s);
  } else {
    analyse_peaked(curve, smooth, s);
  }
  return s;
}

CurveSegments analyse_curve(const cl::RodCurve& curve) { return analyse_curve(curve, estimate_noise(curve)); }

}  // namespace bondlab::calibration
