#include "bondlab/campaign/campaign_html.hpp"

#include <cmath>
#include <sstream>

#include "bondlab/common/html_report.hpp"
#include "bondlab/common/svg_plot.hpp"

namespace bondlab::campaign {
namespace {

using svg::escape;
using svg::format_number;

// A run's curve carries at most about this many records in a plot.
constexpr std::size_t kPlotRecords = 600;

const MeasuredCurve* measured_at(const std::vector<MeasuredCurve>& measured, double sigma3) {
  for (const auto& m : measured)
    if (std::fabs(m.sigma3 - sigma3) <= 1e-9 * sigma3) return &m;
  return nullptr;
}

// The runs of one σ3 panel (all runs without a σ3 axis), as lines coloured by family.
svg::Plot panel(const Plan& plan, const std::vector<RunRow>& rows, const std::vector<MeasuredCurve>& measured,
                std::optional<std::size_t> s3_axis, std::size_t p, bool volumetric) {
  svg::Plot plot;
  plot.title = s3_axis ? "σ3 = " + plan.axes[*s3_axis].values[p].text : std::string("all runs");
  plot.x_label = "axial strain ε_a [%]";
  plot.y_label = volumetric ? "volumetric strain ε_v [%] (dilation > 0)" : "q = (σ1 − σ3)/2 [kPa]";
  plot.css_class = volumetric ? "plot campaign-volumetric" : "plot campaign-q";
  plot.include_zero_y = true;
  std::size_t colour = 0;
  for (const auto& row : rows) {
    if (!row.ok || (s3_axis && row.spec->values[*s3_axis] != p)) continue;
    svg::Series s;
    s.label = family_label(plan, family_of(plan, *row.spec, true), true);
    s.colour = svg::palette(colour++);
    s.css_class = "run";
    s.tooltip = row.spec->name;
    const std::size_t stride = std::max<std::size_t>(1, row.series.size() / kPlotRecords);
    for (std::size_t k = 0; k < row.series.size(); k += stride) {
      s.x.push_back(100 * row.series[k].axial_strain);
      s.y.push_back(volumetric ? 100 * row.series[k].volumetric_strain : row.series[k].q / 1e3);
    }
    plot.series.push_back(std::move(s));
  }
  const MeasuredCurve* lab = s3_axis ? measured_at(measured, plan.axes[*s3_axis].values[p].si) : nullptr;
  if (lab) {
    svg::Series s{"measured", {}, {}, {}, "#000000", svg::Style::points, 2.0, "measured", ""};
    for (std::size_t k = 0; k < lab->q.size(); ++k) {
      s.x.push_back(100 * lab->axial_strain[k]);
      s.y.push_back(volumetric ? 100 * lab->volumetric_strain[k] : lab->q[k] / 1e3);
    }
    plot.series.push_back(std::move(s));
  }
  return plot;
}

std::string curves_section(const Plan& plan, const std::vector<RunRow>& rows,
                           const std::vector<MeasuredCurve>& measured) {
  const auto s3_axis = plan.axis_index("biaxial.sigma3");
  const std::size_t panels = s3_axis ? plan.axes[*s3_axis].values.size() : 1;
  std::ostringstream out;
  out << "<section id=\"curves\"><h2>Stress and volume against axial strain</h2>";
  for (const bool volumetric : {false, true}) {
    out << "<h3>" << (volumetric ? "ε_v – ε_a" : "q – ε_a") << "</h3><div class=\"grid\">";
    for (std::size_t p = 0; p < panels; ++p)
      out << "<figure>" << svg::render(panel(plan, rows, measured, s3_axis, p, volumetric)) << "</figure>";
    out << "</div>";
  }
  out << "</section>";
  return out.str();
}

std::string envelope_plot(const Plan& plan, const std::vector<RunRow>& rows,
                          const std::vector<FamilyFit>& fits, bool peak) {
  svg::Plot plot;
  plot.title = std::string(peak ? "peak" : "residual") + " strength envelopes";
  plot.x_label = "s = (σ1 + σ3)/2 [kPa]";
  plot.y_label = "t = (σ1 − σ3)/2 [kPa]";
  plot.css_class = "plot envelope";
  plot.x_min = 0.0;
  plot.include_zero_y = true;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const auto& fit = fits[k];
    svg::Series points{family_label(plan, fit.family, true),
                       {},
                       {},
                       {},
                       svg::palette(k),
                       svg::Style::points,
                       3.5,
                       "envelope-points",
                       ""};
    double s_max = 0.0;
    for (const auto& row : rows) {
      if (!row.ok || family_of(plan, *row.spec, true) != fit.family) continue;
      points.x.push_back((peak ? row.scalars.p_at_peak : row.scalars.residual_p) / 1e3);
      points.y.push_back((peak ? row.scalars.peak_q : row.scalars.residual_q) / 1e3);
      s_max = std::max(s_max, points.x.back());
    }
    plot.series.push_back(std::move(points));
    const auto& e = peak ? fit.peak : fit.residual;
    if (!e.valid) continue;
    // t = a + b s, drawn from s = 0 to a little beyond the last point.
    const double s_end = 1.1 * s_max;
    plot.series.push_back(
        {"c " + format_number(e.c / 1e3, 3) + " kPa, φ " + format_number(e.phi_deg, 3) + "°",
         {0.0, s_end},
         {e.a / 1e3, e.a / 1e3 + e.b * s_end},
         {},
         svg::palette(k),
         svg::Style::line,
         1.5,
         "envelope-line",
         ""});
  }
  return svg::render(plot);
}

std::string envelope_section(const Plan& plan, const std::vector<RunRow>& rows,
                             const std::vector<FamilyFit>& fits) {
  html::Table table{"envelopes",
                    "sortable",
                    {"family", "strength", "points", "c [kPa]", "c 95 %", "φ [deg]", "φ 95 %", "note"},
                    {},
                    {}};
  const auto interval = [](double lo, double hi, double scale) {
    return std::isfinite(lo) && std::isfinite(hi)
               ? "[" + format_number(lo * scale, 4) + ", " + format_number(hi * scale, 4) + "]"
               : std::string("–");
  };
  for (const auto& fit : fits) {
    for (const bool peak : {true, false}) {
      const auto& e = peak ? fit.peak : fit.residual;
      table.rows.push_back({html::text(family_label(plan, fit.family, true), "text"),
                            html::text(peak ? "peak" : "residual", "text"),
                            html::text(std::to_string(e.points)),
                            html::text(e.valid ? format_number(e.c / 1e3, 4) : "–"),
                            html::text(e.has_interval ? interval(e.c_low, e.c_high, 1e-3) : "–"),
                            html::text(e.valid ? format_number(e.phi_deg, 4) : "–"),
                            html::text(e.has_interval ? interval(e.phi_low_deg, e.phi_high_deg, 1.0) : "–"),
                            html::text(e.note, "text")});
    }
  }
  return "<section id=\"envelopes-section\"><h2>Strength envelopes</h2><p>Least squares t = c cos φ + s sin "
         "φ; 95 % "
         "intervals: Student t with n − 2 degrees of freedom.</p><div class=\"grid\"><figure>" +
         envelope_plot(plan, rows, fits, true) + "</figure><figure>" +
         envelope_plot(plan, rows, fits, false) + "</figure></div>" + html::render(table) + "</section>";
}

std::string runs_section(const std::vector<RunRow>& rows) {
  html::Table table{"runs",
                    "sortable",
                    {"run", "peak q [kPa]", "ε_a at peak [%]", "residual q [kPa]", "min ε_v [%]",
                     "final ε_v [%]", "bonds broken [%]", "wall [s]", "status"},
                    {},
                    {}};
  for (const auto& row : rows) {
    const auto& s = row.scalars;
    const auto cell = [&](double v) { return html::text(row.ok ? format_number(v, 4) : "–"); };
    table.rows.push_back({html::text(row.spec->name, "text"), cell(s.peak_q / 1e3),
                          cell(100 * s.axial_strain_at_peak), cell(s.residual_q / 1e3),
                          cell(100 * s.min_volumetric_strain), cell(100 * s.final_volumetric_strain),
                          cell(100 * s.bonds_broken_fraction), html::text(format_number(row.wall_time_s, 3)),
                          html::text(row.ok ? "done" : "failed: " + row.reason, "text")});
    table.row_classes.push_back(row.ok ? "" : "fail");
  }
  return "<section><h2>Runs</h2>" + html::render(table) + "</section>";
}

std::string trends_section(const nlohmann::json& trends) {
  html::Table table{
      "trends", "", {"trend", "result", "claim", "failed checks", "within the replicate scatter"}, {}, {}};
  for (const auto& t : trends) {
    const std::string verdict = t["pass"].is_null() ? "n/a" : (t["pass"].get<bool>() ? "PASS" : "FAIL");
    std::string claim = t.value("claim", "");
    if (t.contains("note")) claim += " (" + t["note"].get<std::string>() + ")";
    std::string failed;
    if (t.contains("failed_checks"))
      for (const auto& f : t["failed_checks"]) failed += (failed.empty() ? "" : "; ") + f.get<std::string>();
    std::string within;
    if (t.contains("within_scatter"))
      for (const auto& f : t["within_scatter"]) within += (within.empty() ? "" : "; ") + f.get<std::string>();
    table.rows.push_back({html::text(t.value("id", ""), "text"), html::text(verdict, "text verdict-cell"),
                          html::text(claim, "text"), html::text(failed, "text"), html::text(within, "text")});
    table.row_classes.push_back(verdict == "PASS" ? "pass" : (verdict == "FAIL" ? "fail" : ""));
  }
  return "<section id=\"trends-section\"><h2>The paper's trends</h2>" + html::render(table) + "</section>";
}

}  // namespace

std::string campaign_html(const Plan& plan, const std::vector<RunRow>& rows,
                          const std::vector<FamilyFit>& fits, const nlohmann::json& trends,
                          const std::vector<MeasuredCurve>& measured) {
  std::size_t done = 0;
  for (const auto& row : rows) done += row.ok ? 1 : 0;
  std::ostringstream head;
  head << "<h1>bondlab campaign</h1><p class=\"meta\">" << escape(plan.source.string()) << " — "
       << rows.size() << " runs, " << done << " done, " << rows.size() - done << " failed</p>";
  const std::string body = head.str() + trends_section(trends) + curves_section(plan, rows, measured) +
                           envelope_section(plan, rows, fits) + runs_section(rows);
  return html::page("bondlab campaign — " + plan.source.filename().string(), body);
}

}  // namespace bondlab::campaign
