#include "bondlab/specimen/fit_html.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "bondlab/common/html_report.hpp"
#include "bondlab/common/svg_plot.hpp"
#include "curve_figures.hpp"

namespace bondlab::specimen {
namespace {

using svg::escape;
using svg::format_number;

using figures::find_segment;
using figures::swatch;
using figures::z_of;

std::string value_with_unit(double v, const std::string& unit) {
  return format_number(v, 5) + (unit.empty() ? "" : " " + unit);
}

std::vector<figures::ModelCurves> fit_models(const FitPage& page) {
  return {{"start point", "start", "start", "#7f7f7f", svg::Style::dashed, "model-start", &page.start_curves,
           &page.start},
          {"fitted", "fitted", "fitted", "#d62728", svg::Style::line, "model-fitted", &page.fitted_curves,
           &page.fitted}};
}

std::string curves_section(const FitPage& page) {
  std::ostringstream out;
  out << "<section id=\"curves\"><h2>Measured and simulated curves</h2><p>Points: the measured curve. "
         "Dashed: the start point's mean over the replicate samples; solid: the fitted point's. Under each "
         "plot its segments (pre-peak, peak, softening, residual), coloured by their misfit in units of "
         "the noise model, z = √z² (z ≤ 1: within the specimen scatter and the measurement noise).</p>"
      << figures::z_scale_legend();
  const auto models = fit_models(page);
  for (const bool volumetric : {false, true}) {
    out << "<h3>" << (volumetric ? "ε_v – ε_a" : "q – ε_a") << "</h3><div class=\"grid\">";
    for (std::size_t c = 0; c < page.setup.curves.size(); ++c)
      out << "<figure class=\"curve\" data-sigma3=\"" << page.setup.curves[c].sigma3 << "\">"
          << figures::curve_plot(page.setup.curves, c, models, volumetric)
          << figures::misfit_strip(page.setup.curves[c], page.setup.residual_window, models, volumetric)
          << "</figure>";
    out << "</div>";
  }
  out << "</section>";
  return out.str();
}

std::string parameters_section(const FitPage& page) {
  const auto& e = page.estimates;
  const auto& start = page.fit.evaluations.at(page.fit.start);
  html::Table table{"parameters",
                    "",
                    {"parameter", "fitted", "95 % low", "95 % high", "box", "start point", "note"},
                    {},
                    {}};
  for (std::size_t k = 0; k < page.setup.free.size(); ++k) {
    const auto& p = page.setup.free[k];
    table.rows.push_back({html::text(p.key, "text"), html::text(value_with_unit(e.value[k], p.unit)),
                          html::text(format_number(e.low95[k], 5)), html::text(format_number(e.high95[k], 5)),
                          html::text("[" + format_number(p.low, 4) + ", " + format_number(p.high, 4) + "]"),
                          html::text(format_number(start.x.at(k), 5)),
                          html::text(e.at_bound[k] ? "reaches the box" : "", "text")});
  }
  std::ostringstream out;
  out << "<section id=\"fitted\"><h2>Fitted values</h2><p id=\"interval-kind\" data-confidence=\""
      << (e.interval ? 1 : 0) << "\">" << escape(e.estimate_from) << "; "
      << (e.interval ? "95 % intervals from " : "") << escape(e.method) << " (" << e.points << " evaluations)"
      << (e.interval ? "" : ": the ranges are the search's spread, not confidence intervals") << ".</p>"
      << html::render(table);
  if (page.setup.free.size() > 1) {
    html::Table corr{"correlation", "", {""}, {}, {}};
    for (const auto& p : page.setup.free) corr.headers.push_back(p.key);
    for (std::size_t i = 0; i < page.setup.free.size(); ++i) {
      std::vector<html::Cell> row{html::text(page.setup.free[i].key, "text")};
      for (std::size_t j = 0; j < page.setup.free.size(); ++j)
        row.push_back(html::text(format_number(e.correlation.at(i).at(j), 3)));
      corr.rows.push_back(std::move(row));
    }
    out << "<h3>Correlation</h3>" << html::render(corr);
  }
  out << "</section>";
  return out.str();
}

std::string segments_section(const FitPage& page) {
  html::Table table{
      "segments",
      "sortable",
      {"σ3 [kPa]", "segment", "points", "rmse q start [kPa]", "rmse q fitted [kPa]", "rmse ε_v start [%]",
       "rmse ε_v fitted [%]", "z q start", "z q fitted", "z ε_v start", "z ε_v fitted"},
      {},
      {}};
  for (const auto& a : page.start.segments) {
    const auto* b = find_segment(page.fitted, a.sigma3, a.segment);
    const bool all = a.segment == campaign::TriaxialSegment::all;
    const auto z = [&](double z2) { return all ? html::text("–") : html::markup(swatch(z_of(z2))); };
    table.rows.push_back({html::text(format_number(a.sigma3 / 1e3, 4)),
                          html::text(std::string(campaign::to_string(a.segment)), "text"),
                          html::text(std::to_string(a.points)), html::text(format_number(a.rmse_q / 1e3, 4)),
                          html::text(b ? format_number(b->rmse_q / 1e3, 4) : "–"),
                          html::text(format_number(100 * a.rmse_volumetric, 4)),
                          html::text(b ? format_number(100 * b->rmse_volumetric, 4) : "–"), z(a.z2_q),
                          b ? z(b->z2_q) : html::text("–"), z(a.z2_volumetric),
                          b ? z(b->z2_volumetric) : html::text("–")});
    table.row_classes.push_back(all ? "all" : "segment");
  }
  return "<section id=\"segments-section\"><h2>rmse per σ3 and segment, start point and fitted</h2><p>z: the "
         "segment's rms difference over the noise model's σ (its term in the objective is z²); the rows "
         "'all' are the whole curve.</p>" +
         html::render(table) + "</section>";
}

std::string history_section(const FitPage& page) {
  // Per generation: candidates, failed, the best objective, and the best so far.
  struct Generation {
    std::size_t candidates = 0, failed = 0;
    double best = std::numeric_limits<double>::infinity();
  };
  std::map<int, Generation> generations;
  svg::Series all{"candidates", {}, {}, {}, "#7f7f7f", svg::Style::points, 2.5, "candidate", ""};
  for (const auto& e : page.fit.evaluations) {
    auto& g = generations[e.generation];
    ++g.candidates;
    if (!e.ok) {
      ++g.failed;
      continue;
    }
    g.best = std::min(g.best, e.fitness);
    all.x.push_back(e.generation);
    all.y.push_back(std::log10(std::max(e.fitness, 1e-12)));
  }
  svg::Series best{"best of the generation", {}, {}, {}, "#1f77b4", svg::Style::line, 2.0, "best", ""};
  svg::Series so_far{"best so far", {}, {}, {}, "#2ca02c", svg::Style::dashed, 1.6, "best-so-far", ""};
  html::Table table{"generations",
                    "sortable",
                    {"generation", "candidates", "failed", "best objective", "best so far"},
                    {},
                    {}};
  double running = std::numeric_limits<double>::infinity();
  for (const auto& [number, g] : generations) {
    running = std::min(running, g.best);
    if (std::isfinite(g.best)) {
      best.x.push_back(number);
      best.y.push_back(std::log10(std::max(g.best, 1e-12)));
      so_far.x.push_back(number);
      so_far.y.push_back(std::log10(std::max(running, 1e-12)));
    }
    table.rows.push_back({html::text(std::to_string(number)), html::text(std::to_string(g.candidates)),
                          html::text(std::to_string(g.failed)), html::text(format_number(g.best, 5)),
                          html::text(format_number(running, 5))});
  }
  svg::Plot plot;
  plot.title = "the search: objective of every candidate";
  plot.x_label = "generation";
  plot.y_label = "log10 objective (sum of z²)";
  plot.css_class = "plot history";
  // Half a generation either side: the first and the last generation's candidates off the frame.
  plot.x_min = -0.5;
  plot.x_max = generations.empty() ? 0.5 : generations.rbegin()->first + 0.5;
  plot.series = {std::move(all), std::move(best), std::move(so_far)};
  return "<section id=\"history\"><h2>The search, generation by generation</h2><div class=\"grid\"><figure>" +
         svg::render(plot) + "</figure><div>" + html::render(table) + "</div></div></section>";
}

}  // namespace

std::string specimen_fit_html(const FitPage& page) {
  std::size_t failed = 0;
  int last_generation = 0;
  for (const auto& e : page.fit.evaluations) {
    failed += e.ok ? 0 : 1;
    last_generation = std::max(last_generation, e.generation);
  }
  const double start = page.fit.evaluations.at(page.fit.start).fitness;
  std::ostringstream body;
  body << "<h1>Specimen-level calibration</h1><p class=\"meta\">measured: "
       << escape(page.setup.measured_file.string())
       << " · campaign: " << escape(page.setup.campaign_file.string()) << " · " << page.setup.curves.size()
       << " curves, " << page.setup.free.size() << " free parameter(s), " << page.setup.replicates()
       << " replicate sample(s) per candidate</p>"
       << "<p class=\"verdict\" id=\"summary\" data-start=\"" << format_number(start, 8)
       << "\" data-fitted=\"" << format_number(page.fitted.objective, 8) << "\">Objective (sum of "
       << page.fitted.terms << " z² terms): start point " << format_number(start, 4) << " → fitted "
       << format_number(page.fitted.objective, 4) << "; " << page.fit.evaluations.size() << " candidates in "
       << last_generation + 1 << " generations (CMA-ES), " << failed << " failed.</p>";
  if (!page.fitted_note.empty())
    body << "<p class=\"verdict missing\">" << escape(page.fitted_note) << "</p>";
  body << parameters_section(page) << curves_section(page) << segments_section(page) << history_section(page);
  return html::page("bondlab calibrate --triaxial", body.str());
}

}  // namespace bondlab::specimen
