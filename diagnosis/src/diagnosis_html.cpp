#include "bondlab/diagnosis/diagnosis_html.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "bondlab/calibration/features.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/common/svg_plot.hpp"

namespace bondlab::diagnosis {
namespace {

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;
using svg::escape;
using svg::format_number;

// A plot carries at most about this many samples of a curve: the shape is what the eye reads, and
// a page of tens of thousands of points opens slowly.
constexpr std::size_t kPlotSamples = 800;

std::string ratio(double value, double noise) { return format_number(noise > 0.0 ? value / noise : 0.0, 3); }

std::string test_label(const cal::MeasuredTest& test) {
  return test.id() + " (" + std::string(cl::to_string(test.type())) +
         ", F_n = " + format_number(test.normal_force() / 1e3, 4) + " kN)";
}

std::string header(const cal::Dataset& measured, const Diagnosis& d) {
  std::ostringstream out;
  out << "<h1>bondlab diagnose</h1><p class=\"meta\">" << escape(measured.source) << " — "
      << measured.tests.size() << " tests, " << measured.sample_count()
      << " samples; measurement noise σ = " << format_number(d.noise_rms, 4) << " N (rms, from the data); "
      << format_number(d.seconds, 3) << " s";
  if (d.stride > 1)
    out << "; compared on one sample in " << d.stride << " of the longest tests (" << d.samples_compared
        << " of " << d.samples_measured << " samples)";
  out << "</p>";
  return out.str();
}

std::string verdict_section(const Diagnosis& d) {
  std::ostringstream out;
  out << "<section id=\"verdict-section\"><h2>Verdict</h2><div id=\"verdict\" class=\"verdict"
      << (d.missing_effects.empty() ? "" : " missing") << "\">" << escape(d.verdict) << "</div>";
  if (!d.missing_effects.empty()) {
    out << "<p>Selected effects: ";
    for (std::size_t k = 0; k < d.missing_effects.size(); ++k)
      out << (k ? ", " : "") << "<strong class=\"selected-effect\">" << escape(d.missing_effects[k])
          << "</strong>";
    out << "</p>";
  }
  for (const auto& p : d.patterns) out << "<p class=\"pattern\">Pattern: " << escape(p) << "</p>";
  for (const auto& g : d.degenerate) out << "<p class=\"degenerate\">Degenerate: " << escape(g) << "</p>";
  out << "</section>";
  return out.str();
}

// Bars of rmse/σ per test, on one scale for base and final (the largest value fills the column).
std::string bar(double value, double largest, bool final) {
  const double width = largest > 0.0 ? 8.0 * std::clamp(value / largest, 0.0, 1.0) : 0.0;
  return "<span class=\"bar" + std::string(final ? " final" : "") +
         "\" style=\"width:" + format_number(width, 3) + "em\"></span> " + format_number(value, 3);
}

std::string before_after_section(const Diagnosis& d) {
  const bool changed = !d.missing_effects.empty();
  html::Table overall{
      "before-after", "", {"model", "rmse [N]", "rmse / σ", "rms of residual/σ_test"}, {}, {}};
  overall.rows.push_back({html::text("base law", "text"), html::text(format_number(d.base.rmse, 4)),
                          html::text(ratio(d.base.rmse, d.noise_rms)),
                          html::text(format_number(d.base.rmse_in_noise, 3))});
  std::string final_name = "base law";
  for (std::size_t k = 0; k < d.missing_effects.size(); ++k) final_name += " + " + d.missing_effects[k];
  overall.rows.push_back(
      {html::text(changed ? final_name : "final (no effect selected: the base law)", "text"),
       html::text(format_number(d.final_model.rmse, 4)), html::text(ratio(d.final_model.rmse, d.noise_rms)),
       html::text(format_number(d.final_model.rmse_in_noise, 3))});
  html::Table per_test{
      "before-after-tests", "sortable", {"test", "type", "F_n [kN]", "base rmse/σ", "final rmse/σ"}, {}, {}};
  double largest = 0.0;
  std::vector<std::pair<double, double>> values;
  for (std::size_t t = 0; t < d.data.tests.size(); ++t) {
    const double sb = d.base.fit.tests[t].sigma, sf = d.final_model.fit.tests[t].sigma;
    values.emplace_back(sb > 0 ? d.base.test_rmse[t] / sb : 0.0,
                        sf > 0 ? d.final_model.test_rmse[t] / sf : 0.0);
    largest = std::max({largest, values.back().first, values.back().second});
  }
  for (std::size_t t = 0; t < d.data.tests.size(); ++t) {
    const auto& test = d.data.tests[t];
    per_test.rows.push_back({html::text(test.id(), "text"),
                             html::text(std::string(cl::to_string(test.type())), "text"),
                             html::text(format_number(test.normal_force() / 1e3, 4)),
                             html::markup(bar(values[t].first, largest, false)),
                             html::markup(bar(values[t].second, largest, true))});
  }
  return "<section><h2>Before and after</h2><p>The misfit of the base law and of the model the diagnosis "
         "ends "
         "with, in newtons and in units of the measurement noise σ.</p>" +
         html::render(overall) + html::render(per_test) + "</section>";
}

// The flagged samples of test t: per systematic segment that covers it, the range of its branch.
struct Marked {
  const SegmentStats* segment;
  cal::IndexRange range;  // empty for an envelope segment (marked at the peak)
};
std::vector<std::vector<Marked>> flagged_ranges(const Diagnosis& d,
                                                const std::vector<cal::AnalysedTest>& staged) {
  std::vector<std::vector<Marked>> marked(d.data.tests.size());
  for (const auto& s : d.base.segments) {
    if (!s.systematic) continue;
    for (const auto t : s.test_indices) {
      if (t >= marked.size()) continue;
      if (s.branch == cl::CurveBranch::envelope_peak) {
        marked[t].push_back({&s, {}});
        continue;
      }
      for (const auto& b : staged[t].segments.branches())
        if (b.kind == s.branch) marked[t].push_back({&s, b.range});
    }
  }
  return marked;
}

// A curve's samples for the page: every sample of a short branch, one in `stride` of a long one.
struct PlotSamples {
  std::size_t stride = 1;
  [[nodiscard]] std::vector<double> operator()(const std::vector<double>& v, double scale,
                                               cal::IndexRange range) const {
    std::vector<double> out;
    for (std::size_t i = range.begin; i < std::min(range.end, v.size());
         i += (range.size() > kPlotSamples ? stride : 1))
      out.push_back(v[i] * scale);
    return out;
  }
};

// The flagged segments over the measured curve, coloured by their misfit in noise units; an
// envelope segment rings the measured peak.
void add_flagged_series(svg::Plot& plot, const cl::RodCurve& curve, const cal::AnalysedTest& staged,
                        const std::vector<Marked>& marked, const PlotSamples& take) {
  for (const auto& m : marked) {
    const std::string colour = svg::misfit_colour(m.segment->rmse_in_noise());
    const std::string tip = segment_label(*m.segment) + ": " + describe(*m.segment);
    if (m.range.empty()) {
      const std::size_t k = std::min(staged.segments.peak_index, curve.force.size() - 1);
      plot.series.push_back({"",
                             {curve.displacement[k] * 1e3},
                             {curve.force[k] * 1e-3},
                             {},
                             colour,
                             svg::Style::points,
                             5.5,
                             "flagged-segment flagged-envelope",
                             tip});
      continue;
    }
    plot.series.push_back({"",
                           take(curve.displacement, 1e3, m.range),
                           take(curve.force, 1e-3, m.range),
                           {},
                           colour,
                           svg::Style::points,
                           2.4,
                           "flagged-segment",
                           tip});
  }
}

std::string test_caption(const Diagnosis& d, std::size_t t, const std::vector<Marked>& marked) {
  std::string caption = "rmse " + format_number(d.base.test_rmse[t], 4) +
                        " N = " + ratio(d.base.test_rmse[t], d.base.fit.tests[t].sigma) + " σ (base)";
  if (!d.missing_effects.empty())
    caption += ", " + ratio(d.final_model.test_rmse[t], d.final_model.fit.tests[t].sigma) + " σ (final)";
  for (const auto& m : marked) caption += "; flagged: " + segment_label(*m.segment);
  return caption;
}

std::string test_plot(const Diagnosis& d, std::size_t t, const cal::AnalysedTest& staged,
                      const std::vector<Marked>& marked) {
  const auto& curve = d.data.tests[t].curve;
  const PlotSamples take{std::max<std::size_t>(1, (curve.force.size() + kPlotSamples - 1) / kPlotSamples)};
  const cal::IndexRange all{0, curve.force.size()};
  svg::Plot plot;
  plot.title = test_label(d.data.tests[t]);
  plot.x_label = "displacement [mm]";
  plot.y_label = "force [kN]";
  plot.css_class = "plot test-curve";
  plot.id = "curve-" + std::to_string(t);
  plot.include_zero_y = true;
  plot.series.push_back({"measured",
                         take(curve.displacement, 1e3, all),
                         take(curve.force, 1e-3, all),
                         {},
                         "#9a9a9a",
                         svg::Style::points,
                         1.3,
                         "measured",
                         ""});
  add_flagged_series(plot, curve, staged, marked, take);
  plot.series.push_back({"base law",
                         take(curve.displacement, 1e3, all),
                         take(d.base.fit.tests[t].model, 1e-3, all),
                         {},
                         "#1f77b4",
                         svg::Style::line,
                         1.8,
                         "model-base",
                         ""});
  if (!d.missing_effects.empty())
    plot.series.push_back({"base + selected effects",
                           take(curve.displacement, 1e3, all),
                           take(d.final_model.fit.tests[t].model, 1e-3, all),
                           {},
                           "#2ca02c",
                           svg::Style::dashed,
                           1.8,
                           "model-final",
                           ""});
  return "<figure class=\"test\" data-test=\"" + escape(curve.test_id) + "\">" + svg::render(plot) +
         "<figcaption>" + escape(test_caption(d, t, marked)) + "</figcaption></figure>";
}

std::string curves_section(const Diagnosis& d) {
  const auto staged = cal::analyse_dataset(d.data);
  const auto marked = flagged_ranges(d, staged);
  std::ostringstream out;
  out << "<section id=\"curves\"><h2>Measured and fitted curves</h2><p>Grey: measured; blue: the base law";
  if (!d.missing_effects.empty()) out << "; green, dashed: the base law with the selected effects";
  out << ". Coloured: the samples of the flagged segments, by the segment's misfit in units of the noise "
         "(a ring: a test's peak in a flagged envelope segment); hover for the segment's description.</p>"
      << svg::misfit_scale() << "<div class=\"grid\">";
  for (std::size_t t = 0; t < d.data.tests.size(); ++t) out << test_plot(d, t, staged[t], marked[t]);
  out << "</div></section>";
  return out.str();
}

std::string segments_section(const Diagnosis& d) {
  html::Table table{
      "segments",
      "sortable",
      {"", "segment", "tests", "n", "rmse [N]", "rmse/σ", "bias [N]", "runs z", "agree t", "flagged"},
      {},
      {}};
  for (const auto& s : d.base.segments) {
    const std::string swatch =
        s.systematic ? "<span class=\"swatch\" style=\"background:" + svg::misfit_colour(s.rmse_in_noise()) +
                           "\"></span>"
                     : "";
    table.rows.push_back(
        {html::markup(swatch), html::text(segment_label(s), "text"), html::text(std::to_string(s.tests)),
         html::text(std::to_string(s.n)), html::text(format_number(s.rmse, 4)),
         html::text(format_number(s.rmse_in_noise(), 3)), html::text(format_number(s.bias, 4)),
         html::text(format_number(s.runs_z, 3)), html::text(format_number(s.consistency_t, 3)),
         html::text(s.systematic ? describe(s) : "", "text")});
    table.row_classes.push_back(s.systematic ? "flagged" : "");
  }
  return "<section><h2>Where: segments of the base law's misfit, worst first</h2><p>Flagged (systematic): at "
         "least 3 σ, runs z ≤ −3 and consistent across specimens.</p>" +
         html::render(table) + "</section>";
}

std::string ranking_table(const Diagnosis& d, std::size_t k) {
  const auto& step = d.steps[k];
  html::Table table{
      k == 0 ? "ranking" : "ranking-step-" + std::to_string(k + 1),
      "sortable ranking",
      {"rank", "effect", "ΔBIC", "ΔAIC", "rmse [N]", "rmse/σ", "explains", "ΔBIC there", "status"},
      {},
      {}};
  for (std::size_t i = 0; i < step.candidates.size(); ++i) {
    const auto& c = step.candidates[i];
    const bool chosen = step.chosen && *step.chosen == i;
    std::string there = "–";
    if (c.where_they_differ && !c.where_they_differ->segments.empty())
      there = format_number(c.where_they_differ->delta_bic, 4);
    table.rows.push_back(
        {html::text(std::to_string(i + 1)), html::text(std::string(c.effect->name()), "text"),
         html::text(format_number(c.delta_bic, 5)), html::text(format_number(c.delta_aic, 5)),
         html::text(format_number(c.model.rmse, 4)), html::text(ratio(c.model.rmse, d.noise_rms)),
         html::text(format_number(100.0 * std::max(c.explained, 0.0), 3) + " %"), html::text(there),
         html::text(chosen ? "selected" : (c.supported ? "supported" : ""), "text")});
    table.row_classes.push_back(chosen ? "selected" : "");
  }
  return "<h3>Step " + std::to_string(k + 1) +
         (k == 0 ? " (on the base law)" : " (on the selection so far)") + "</h3>" + html::render(table);
}

std::string ranking_section(const Diagnosis& d) {
  std::string out =
      "<section id=\"ranking-section\"><h2>Which effect: the candidates ranked</h2><p>Each candidate is "
      "fitted as "
      "a nested extension of the law; ΔBIC &lt; −10 is clear support; “explains”: the largest share of a "
      "flagged segment's excess error it removes.</p>";
  if (d.steps.empty()) out += "<p>No candidate effect was fitted.</p>";
  for (std::size_t k = 0; k < d.steps.size(); ++k) out += ranking_table(d, k);
  return out + "</section>";
}

std::string parameters_section(const Diagnosis& d) {
  html::Table table{
      "parameters", "", {"parameter", "value", "unit", "standard error", "95 % interval", "note"}, {}, {}};
  for (const auto& p : d.calibrated.parameters) {
    const std::string interval = p.ci95_low && p.ci95_high ? "[" + format_number(*p.ci95_low, 4) + ", " +
                                                                 format_number(*p.ci95_high, 4) + "]"
                                                           : "–";
    table.rows.push_back({html::text(p.name, "text"), html::text(format_number(p.value, 5)),
                          html::text(p.unit, "text"),
                          html::text(p.standard_error ? format_number(*p.standard_error, 3) : "–"),
                          html::text(interval), html::text(p.fixed ? "fixed" : p.note, "text")});
  }
  return "<section><h2>The base law as calibrated</h2>" + html::render(table) + "</section>";
}

std::string outliers_section(const cal::Dataset& measured, const Diagnosis& d) {
  if (d.outliers.empty()) return {};
  std::ostringstream out;
  out << "<section id=\"outliers\"><h2>Outlier tests, left out</h2><ul>";
  for (const auto& o : d.outliers)
    out << "<li><strong>" << escape(o.test_id) << "</strong> (" << escape(test_label(measured.tests[o.index]))
        << "): " << escape(o.describe()) << "</li>";
  out << "</ul>";
  if (d.outliers_kept) {
    out << "<p>With them kept: base rmse " << format_number(d.outliers_kept->base_rmse, 4) << " N; missing effects: "
        << escape(d.outliers_kept->missing_effects.empty() ? std::string("none") : [&] {
             std::string s;
             for (const auto& e : d.outliers_kept->missing_effects) s += (s.empty() ? "" : ", ") + e;
             return s;
           }())
        << ".</p>";
  }
  out << "</section>";
  return out.str();
}

}  // namespace

std::string diagnosis_html(const calibration::Dataset& measured, const Diagnosis& d) {
  const std::string body = header(measured, d) + verdict_section(d) + before_after_section(d) +
                           curves_section(d) + segments_section(d) + ranking_section(d) +
                           parameters_section(d) + outliers_section(measured, d);
  return html::page("bondlab diagnose — " + measured.source, body);
}

}  // namespace bondlab::diagnosis
