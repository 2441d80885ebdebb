// The diagnosis as the text `bondlab diagnose` prints: how far the base law misses (overall, per
// test, the outliers left out), where (the segments worst first, the flagged ones in words, the
// patterns), which effect (every step of the forward selection with its candidates ranked), and the
// verdict.
#include <fmt/ostream.h>

#include <algorithm>
#include <ostream>
#include <string>

#include "bondlab/diagnosis/diagnosis_report.hpp"

namespace bondlab::diagnosis {

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;

namespace {

// 1. How far: the base law's misfit overall and per test, and the outlier tests left out.
void print_how_far(std::ostream& out, const cal::Dataset& measured, const Diagnosis& d) {
  const auto& data = d.data;  // without the outlier tests, which the per-test figures follow
  // One σ throughout (the rms noise of the dataset), as in the verdict; the per-test figure follows.
  fmt::print(
      out,
      "1. How far: the base law misses by rmse {:.4g} N = {:.2f} σ, measurement noise σ = {:.4g} N (rms, "
      "from the data);\n   in each test's own noise units the misfit is {:.2f} (rms)\n",
      d.base.rmse, d.noise_rms > 0.0 ? d.base.rmse / d.noise_rms : 0.0, d.noise_rms, d.base.rmse_in_noise);
  fmt::print(out, "   {:<12} {:<12} {:>9} {:>10} {:>9} {:>8}\n", "test", "type", "F_n[kN]", "rmse[N]",
             "noise[N]", "rmse/σ");
  for (std::size_t t = 0; t < data.tests.size(); ++t) {
    const auto& fit = d.base.fit.tests[t];
    fmt::print(out, "   {:<12} {:<12} {:9.3f} {:10.4g} {:9.4g} {:8.2f}\n", fit.test_id,
               cl::to_string(data.tests[t].type()), data.tests[t].normal_force() / 1e3, d.base.test_rmse[t],
               d.noise[t], fit.sigma > 0 ? d.base.test_rmse[t] / fit.sigma : 0.0);
  }
  for (const auto& o : d.outliers) {
    fmt::print(out, "   {:<12} {:<12} {:9.3f}   OUTLIER, left out: {}\n", o.test_id,
               cl::to_string(measured.tests[o.index].type()), measured.tests[o.index].normal_force() / 1e3,
               o.describe());
  }
}

// 2. Where: the base law's segments, worst first, the flagged ones in words, the patterns.
void print_where(std::ostream& out, const Diagnosis& d) {
  out << "\n2. Where (segments, worst first; * = systematic: ≥ 3σ, runs z ≤ -3, consistent across "
         "specimens;\n   envelope_peak: the tests' peaks against the law's strength, n = tests, σ = their "
         "replicate scatter of "
      << std::to_string(100.0 * d.peak_scatter).substr(0, 4) << " % ⊕ the peak's own error)\n";
  fmt::print(out, "   {:<36} {:>6} {:>10} {:>8} {:>10} {:>8} {:>8}\n", "segment", "n", "rmse[N]", "rmse/σ",
             "bias[N]", "runs z", "agree t");
  std::size_t shown = 0;
  for (const auto& s : d.base.segments) {
    if (++shown > 20 && !s.systematic) continue;
    fmt::print(out, " {} {:<36} {:6} {:10.4g} {:8.2f} {:+10.4g} {:8.1f} {:8.1f}\n", s.systematic ? "*" : " ",
               segment_label(s), s.n, s.rmse, s.rmse_in_noise(), s.bias, s.runs_z, s.consistency_t);
  }
  bool any = false;
  for (const auto& s : d.base.segments) {
    if (!s.systematic) continue;
    if (!any) out << "   flagged:\n";
    any = true;
    out << "   - " << describe(s) << "\n";
  }
  if (!any) out << "   no segment is systematically off: what remains is noise and specimen scatter\n";
  for (const auto& p : d.patterns) out << "   pattern: " << p << "\n";
}

// 3. Which effect: every step of the forward selection, its candidates ranked. "there": ΔBIC where the
// candidate and the selection so far differ, both refitted there (where_they_differ.hpp), for the
// candidates the flagged segments alone do not support.
void print_which(std::ostream& out, const Diagnosis& d) {
  out << "\n3. Which effect (each fitted as a nested extension; ΔBIC < -10 is clear support)\n";
  for (std::size_t k = 0; k < d.steps.size(); ++k) {
    const auto& step = d.steps[k];
    out << "   step " << k + 1 << (k == 0 ? " (on the base law)" : " (on the selection so far)") << ":\n";
    fmt::print(out, "   {:<26} {:>10} {:>10} {:>10} {:>8} {:>9} {:>9}  \n", "effect", "ΔBIC", "ΔAIC",
               "rmse[N]", "rmse/σ", "explains", "there");
    for (std::size_t i = 0; i < step.candidates.size(); ++i) {
      const auto& c = step.candidates[i];
      const std::string there = c.where_they_differ && !c.where_they_differ->segments.empty()
                                    ? fmt::format("{:.1f}", c.where_they_differ->delta_bic)
                                    : "-";
      fmt::print(out, "   {:<26} {:10.1f} {:10.1f} {:10.4g} {:8.2f} {:8.0f}% {:>9}  {}\n", c.effect->name(),
                 c.delta_bic, c.delta_aic, c.model.rmse, d.noise_rms > 0.0 ? c.model.rmse / d.noise_rms : 0.0,
                 100.0 * std::max(c.explained, 0.0), there,
                 step.chosen && *step.chosen == i ? "<- selected" : (c.supported ? "supported" : ""));
    }
  }
}

}  // namespace

void write_text_report(std::ostream& out, const cal::Dataset& measured, const Diagnosis& d) {
  fmt::print(out, "bondlab diagnose {} — {} tests, {} samples ({:.2f} s)\n\n", measured.source,
             measured.tests.size(), measured.sample_count(), d.seconds);
  if (d.stride > 1) {
    out << "   densely logged: compared on one sample in " << d.stride << " of the longest tests ("
        << d.samples_compared << " of " << d.samples_measured << " samples, each test's failure kept),\n"
        << "   the resolution the verdict is stated at whatever the logging rate "
           "(calibration/decimate.hpp)\n\n";
  }
  print_how_far(out, measured, d);
  print_where(out, d);
  print_which(out, d);
  out << "\nVerdict: " << d.verdict << "\n";
}

}  // namespace bondlab::diagnosis
