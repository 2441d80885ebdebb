#include "bondlab/specimen/diagnosis_html.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "bondlab/common/html_report.hpp"
#include "bondlab/common/svg_plot.hpp"
#include "curve_figures.hpp"
#include "diagnosis_report.hpp"

namespace bondlab::specimen {
namespace {

using svg::escape;
using svg::format_number;

std::string joined(const std::vector<std::string>& items, const std::string& separator = ", ") {
  std::string text;
  for (const auto& item : items) text += (text.empty() ? "" : separator) + item;
  return text;
}

// "base law", or the effects the final model added ("base law + bond_rolling").
std::string model_name(const ModelState& m) {
  return m.effects.empty() ? "base law" : "base law + " + joined(m.effects, " + ");
}

std::vector<figures::ModelCurves> models(const SpecimenDiagnosis& d) {
  std::vector<figures::ModelCurves> out{{"base law (fitted)", "base", "base", "#7f7f7f", svg::Style::dashed,
                                         "model-base", &d.base.curves, &d.base.misfit}};
  if (!d.missing_effects.empty())
    out.push_back({model_name(d.final_model) + " (fitted)", "final", "final", "#d62728", svg::Style::line,
                   "model-final", &d.final_model.curves, &d.final_model.misfit});
  return out;
}

std::string curves_section(const SpecimenDiagnosis& d, const SpecimenSetup& setup) {
  const auto shown = models(d);
  std::ostringstream out;
  out << "<section id=\"curves\"><h2>Measured and simulated curves</h2><p>Points: the measured curve. "
         "Dashed: "
         "the base law's best fit, the mean over the replicate samples"
      << (d.missing_effects.empty()
              ? ""
              : "; solid: the final model's (" + escape(model_name(d.final_model)) + ")")
      << ". Under each plot its segments (pre-peak, peak, softening, residual), coloured by their misfit "
         "in units of the noise model (the scatter between replicate specimens), z = √z²; a segment "
         "beyond z = 2 is a failure of the model.</p>"
      << figures::z_scale_legend();
  for (const bool volumetric : {false, true}) {
    out << "<h3>" << (volumetric ? "ε_v – ε_a" : "q – ε_a") << "</h3><div class=\"grid\">";
    for (std::size_t c = 0; c < setup.curves.size(); ++c)
      out << "<figure class=\"curve\" data-sigma3=\"" << setup.curves[c].sigma3 << "\">"
          << figures::curve_plot(setup.curves, c, shown, volumetric)
          << figures::misfit_strip(setup.curves[c], setup.residual_window, shown, volumetric) << "</figure>";
    out << "</div>";
  }
  out << "</section>";
  return out.str();
}

// The segments of a model beyond the specimen scatter (diagnosis_report.hpp's rule), as a list.
std::string beyond_scatter_list(const Misfit& m) {
  std::vector<std::string> items;
  for (const auto& f : beyond_scatter(m)) {
    const std::string segment(campaign::to_string(f.segment));
    items.push_back("<li data-sigma3=\"" + format_number(f.sigma3, 8) + "\" data-segment=\"" + segment +
                    "\" data-quantity=\"" + (f.volumetric ? "volumetric" : "q") +
                    "\">σ3 = " + format_number(f.sigma3 / 1e3, 4) + " kPa " + segment + " " +
                    (f.volumetric ? "ε_v" : "q") + " (z " + format_number(f.z, 3) + ")</li>");
  }
  return items.empty() ? "<p>nowhere</p>" : "<ul>" + joined(items, "") + "</ul>";
}

std::string where_section(const SpecimenDiagnosis& d) {
  std::ostringstream out;
  out << "<section id=\"where\"><h2>Where the model fails beyond the specimen scatter</h2>"
      << "<h3>base law</h3><div class=\"beyond\" id=\"beyond-base\">" << beyond_scatter_list(d.base.misfit)
      << "</div>";
  if (!d.missing_effects.empty())
    out << "<h3>" << escape(model_name(d.final_model)) << "</h3><div class=\"beyond\" id=\"beyond-final\">"
        << beyond_scatter_list(d.final_model.misfit) << "</div>";
  out << "</section>";
  return out.str();
}

std::string candidates_section(const SpecimenDiagnosis& d) {
  html::Table table{"candidates",
                    "sortable",
                    {"round", "effect", "added to", "objective", "ΔJ", "Δk", "ΔBIC", "signature z²",
                     "signature at", "identifiable", "selected", "fitted values", "runs"},
                    {},
                    {}};
  for (const auto& r : d.candidates) {
    std::vector<std::string> values;
    for (std::size_t k = 0; k < r.keys.size(); ++k)
      values.push_back(r.keys[k] + " " + format_number(r.values[k], 4));
    const std::string at = format_number(r.at_top.sigma3 / 1e3, 4) + " kPa " +
                           std::string(campaign::to_string(r.at_top.segment)) + " " +
                           (r.at_top.volumetric ? "ε_v" : "q");
    table.rows.push_back(
        {html::text(std::to_string(r.round)), html::text(r.effect, "text"),
         html::text(r.model.empty() ? "base law" : joined(r.model, " + "), "text"),
         html::text(r.ok ? format_number(r.objective, 5) : "failed: " + r.reason),
         html::text(format_number(r.delta_objective, 4)), html::text(std::to_string(r.extra_parameters)),
         html::text(format_number(r.delta_bic, 4)), html::text(format_number(r.at_top.z2, 4)),
         html::text(at, "text"), html::text(r.identifiable ? "yes" : "no: within the scatter", "text"),
         html::text(r.selected ? "selected" : "", "text"), html::text(joined(values), "text"),
         html::text(std::to_string(r.evaluations))});
    table.row_classes.push_back(r.selected ? "selected" : r.identifiable ? "candidate" : "not-identifiable");
  }
  std::ostringstream out;
  out << "<section id=\"candidates-section\"><h2>Candidate effects, by round</h2><p>Each candidate is fitted "
         "with the base parameters refitted, its misfit weighed with the base fit's noise model, so that "
         "the objectives J (sums of z² over "
      << d.base.misfit.terms
      << " terms) compare: ΔBIC = ΔJ + Δk ln n. Selected: the identifiable candidate of the lowest ΔBIC "
         "below "
      << format_number(kSelectionBic, 3)
      << " in its round. Signature: the largest z² between the model with the effect off and at the top "
         "of its range; below 1 the effect is not identifiable from these data.</p>"
      << html::render(table) << "</section>";
  return out.str();
}

std::string features_section(const SpecimenDiagnosis& d, const SpecimenSetup& setup) {
  const bool final_differs = !d.missing_effects.empty();
  std::vector<std::string> headers{"σ3 [kPa]", "feature", "measured", "base mean ± sd", "z base"};
  if (final_differs) headers.insert(headers.end(), {"final mean ± sd", "z final"});
  html::Table table{"features", "sortable", headers, {}, {}};
  const auto shown = [](double v, std::string_view unit) {
    return unit == "Pa" ? format_number(v / 1e3, 4) + " kPa" : format_number(v, 4);
  };
  const auto z_cell = [](const FeatureComparison& f) {
    if (!std::isfinite(f.z)) return html::text("–");
    return html::text(format_number(f.z, 3) + (f.flagged ? " *" : ""), f.flagged ? "flagged" : "");
  };
  for (std::size_t k = 0; k < d.base_features.size() && k < setup.curves.size(); ++k) {
    for (std::size_t i = 0; i < d.base_features[k].size(); ++i) {
      const auto& b = d.base_features[k][i];
      const auto unit = feature_unit(b.feature);
      std::vector<html::Cell> row{
          html::text(format_number(setup.curves[k].sigma3 / 1e3, 4)),
          html::text(std::string(to_string(b.feature)), "text"), html::text(shown(b.measured, unit)),
          html::text(shown(b.model_mean, unit) + " ± " + shown(b.model_sd, unit)), z_cell(b)};
      bool flagged = b.flagged;
      if (final_differs && k < d.final_features.size() && i < d.final_features[k].size()) {
        const auto& f = d.final_features[k][i];
        row.push_back(html::text(shown(f.model_mean, unit) + " ± " + shown(f.model_sd, unit)));
        row.push_back(z_cell(f));
        flagged = flagged || f.flagged;
      }
      table.rows.push_back(std::move(row));
      table.row_classes.push_back(flagged ? "flagged" : "feature");
    }
  }
  return "<section id=\"features-section\"><h2>Features of each curve against the models' "
         "replicates</h2><p>z: "
         "(measured − mean) / (sd √(1 + 1/R)), R replicate samples; * beyond 2 (the specimen scatter). With "
         "two replicates an sd has one degree of freedom: a flag is a pointer, the verdict rests on the "
         "misfit.</p>" +
         html::render(table) + "</section>";
}

}  // namespace

std::string specimen_diagnosis_html(const SpecimenDiagnosis& d, const SpecimenSetup& setup) {
  std::ostringstream body;
  body << "<h1>Specimen-level diagnosis</h1><p class=\"meta\">measured: "
       << escape(setup.measured_file.string()) << " · campaign: " << escape(setup.campaign_file.string())
       << " · " << setup.curves.size() << " curves, base free parameters " << escape(joined(d.base.keys))
       << ", " << setup.replicates() << " replicate sample(s) per candidate, " << d.candidates.size()
       << " candidate fit(s), " << d.dem_runs << " DEM runs</p>"
       << "<p class=\"verdict" << (d.missing_effects.empty() ? "" : " missing")
       << "\" id=\"verdict\" data-missing=\"" << escape(joined(d.missing_effects))
       << "\" data-not-identifiable=\"" << escape(joined(d.not_identifiable)) << "\" data-base=\""
       << format_number(d.base.misfit.objective, 8) << "\" data-final=\""
       << format_number(d.final_model.misfit.objective, 8) << "\">" << escape(d.verdict) << "</p>"
       << curves_section(d, setup) << where_section(d) << candidates_section(d) << features_section(d, setup);
  return html::page("bondlab diagnose --triaxial", body.str());
}

}  // namespace bondlab::specimen
