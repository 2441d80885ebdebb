#include "diagnosis_report.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>

#include "bondlab/common/atomic_file.hpp"
#include "misfit_json.hpp"

namespace bondlab::specimen {
namespace {

using json = nlohmann::json;

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i)
    text += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return text;
}

std::string kpa(double pa) { return fmt::format("{:g} kPa", pa / 1e3); }

// The model's segments beyond the specimen scatter: "σ3 = 100 kPa residual q (z 3.4)".
std::vector<std::string> failures(const Misfit& m) {
  std::vector<std::string> out;
  for (const auto& f : beyond_scatter(m))
    out.push_back(fmt::format("σ3 = {} {} {} (z {:.1f})", kpa(f.sigma3), campaign::to_string(f.segment),
                              f.volumetric ? "ε_v" : "q", f.z));
  return out;
}

// The rmse of q over every measured point of every curve [Pa].
double rmse_q(const Misfit& m) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& s : m.segments)
    if (s.segment == campaign::TriaxialSegment::all)
      sum += s.rmse_q * s.rmse_q * static_cast<double>(s.points), n += s.points;
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

std::string error_change(const ModelState& before, const ModelState& after) {
  return fmt::format(
      "the error falls from {:.4g} to {:.4g} (the objective, a sum of {} z² terms; rmse of q {:.3g} -> "
      "{:.3g} kPa)",
      before.misfit.objective, after.misfit.objective, after.misfit.terms, rmse_q(before.misfit) / 1e3,
      rmse_q(after.misfit) / 1e3);
}

std::string values_text(const CandidateResult& r) {
  std::string text;
  for (std::size_t k = r.keys.size() - r.extra_parameters; k < r.keys.size(); ++k)
    text += fmt::format("{}{} {:.4g}", text.empty() ? "" : ", ", r.keys[k].substr(r.keys[k].rfind('.') + 1),
                        r.values[k]);
  return text;
}

std::string verdict_text(const SpecimenDiagnosis& d) {
  std::string text;
  if (!d.missing_effects.empty()) {
    text = d.missing_effects.size() > 1 ? "Missing effects, in order: " : "Missing effect: ";
    bool later = false;
    for (const auto& r : d.candidates) {
      if (!r.selected) continue;
      text += fmt::format("{}{} (ΔBIC {:.1f}; {})", later ? "; then " : "", r.effect, r.delta_bic,
                          values_text(r));
      later = true;
    }
    text += ". With " + joined(d.missing_effects) + " " + error_change(d.base, d.final_model) + ".";
  } else {
    const auto best =
        std::min_element(d.candidates.begin(), d.candidates.end(),
                         [](const auto& a, const auto& b) { return a.delta_bic < b.delta_bic; });
    text = fmt::format(
        "No missing effect: no candidate lowers the BIC by more than {:g} with a signature beyond the "
        "specimen scatter",
        -kSelectionBic);
    if (best != d.candidates.end())
      text += fmt::format(" (best: {}, ΔBIC {:.1f})", best->effect, best->delta_bic);
    text += fmt::format("; the base law's objective is {:.4g} over {} z² terms.", d.base.misfit.objective,
                        d.base.misfit.terms);
  }
  const auto left = failures(d.final_model.misfit);
  if (!left.empty()) text += " Still beyond the specimen scatter: " + joined(left) + ".";
  if (!d.not_identifiable.empty())
    text += " Not identifiable from these data: " + joined(d.not_identifiable) +
            " (even at the top of its range its curves differ from the model's by less than the specimen "
            "scatter).";
  return text;
}

json features_json(const std::vector<std::vector<FeatureComparison>>& features, const SpecimenSetup& setup) {
  json out = json::array();
  for (std::size_t k = 0; k < features.size(); ++k)
    for (const auto& f : features[k])
      out.push_back({{"sigma3_Pa", setup.curves[k].sigma3},
                     {"feature", to_string(f.feature)},
                     {"unit", feature_unit(f.feature)},
                     {"measured", f.measured},
                     {"model_mean", f.model_mean},
                     {"model_sd", f.model_sd},
                     {"z", std::isfinite(f.z) ? json(f.z) : json(nullptr)},
                     {"flagged", f.flagged}});
  return out;
}

json model_json(const ModelState& m, const std::vector<std::vector<FeatureComparison>>& features,
                const SpecimenSetup& setup) {
  json values = json::object();
  for (std::size_t k = 0; k < m.keys.size(); ++k) values[m.keys[k]] = m.values[k];
  return {{"effects", m.effects},
          {"parameters", values},
          {"objective", m.misfit.objective},
          {"terms", m.misfit.terms},
          {"rmse_q_Pa", rmse_q(m.misfit)},
          {"segments", segments_json(m.misfit)},
          {"beyond_scatter", failures(m.misfit)},
          {"features", features_json(features, setup)}};
}

json candidate_json(const CandidateResult& r) {
  json values = json::object();
  for (std::size_t k = 0; k < r.keys.size(); ++k) values[r.keys[k]] = r.values[k];
  return {{"round", r.round},
          {"effect", r.effect},
          {"added_to", r.model},
          {"fit", r.dir.string()},
          {"parameters", values},
          {"extra_parameters", r.extra_parameters},
          {"objective", r.objective},
          {"delta_objective", r.delta_objective},
          {"delta_bic", r.delta_bic},
          {"signature",
           {{"z2", r.at_top.z2},
            {"sigma3_Pa", r.at_top.sigma3},
            {"segment", campaign::to_string(r.at_top.segment)},
            {"quantity", r.at_top.volumetric ? "volumetric_strain" : "q"}}},
          {"identifiable", r.identifiable},
          {"selected", r.selected},
          {"evaluations", r.evaluations}};
}

}  // namespace

std::vector<ScatterFailure> beyond_scatter(const Misfit& m) {
  std::vector<ScatterFailure> out;
  for (const auto& s : m.segments) {
    if (s.segment == campaign::TriaxialSegment::all) continue;
    for (const bool volumetric : {false, true}) {
      const double z2 = volumetric ? s.z2_volumetric : s.z2_q;
      if (z2 > kFailureZ2) out.push_back({s.sigma3, s.segment, volumetric, std::sqrt(z2)});
    }
  }
  return out;
}

void finish_diagnosis(SpecimenDiagnosis& d, const SpecimenSetup& setup, std::size_t evaluations) {
  for (std::size_t k = 0; k < setup.curves.size(); ++k) {
    d.base_features.push_back(
        compare_features(setup.curves[k], d.base.curves.at(k).replicates, setup.residual_window));
    d.final_features.push_back(
        compare_features(setup.curves[k], d.final_model.curves.at(k).replicates, setup.residual_window));
  }
  for (const auto& r : d.candidates)
    if (!r.identifiable &&
        std::find(d.not_identifiable.begin(), d.not_identifiable.end(), r.effect) == d.not_identifiable.end())
      d.not_identifiable.push_back(r.effect);
  d.dem_runs = evaluations * setup.curves.size() * setup.replicates();
  d.verdict = verdict_text(d);
}

void write_diagnosis_json(const std::filesystem::path& file, const SpecimenDiagnosis& d,
                          const SpecimenSetup& setup) {
  json candidates = json::array();
  for (const auto& r : d.candidates) candidates.push_back(candidate_json(r));
  const json out = {{"format", "bondlab-specimen-diagnosis/1"},
                    {"measured", setup.measured_file.string()},
                    {"campaign", setup.campaign_file.string()},
                    {"replicates", setup.replicates()},
                    {"method",
                     {{"evidence", "delta_bic = delta_objective + extra_parameters * ln(terms)"},
                      {"selection_bic", kSelectionBic},
                      {"failure_z2", kFailureZ2},
                      {"identifiable_signature_z2", 1.0}}},
                    {"base", model_json(d.base, d.base_features, setup)},
                    {"final", model_json(d.final_model, d.final_features, setup)},
                    {"candidates", candidates},
                    {"dem_runs", d.dem_runs},
                    {"verdict",
                     {{"missing_effects", d.missing_effects},
                      {"not_identifiable", d.not_identifiable},
                      {"text", d.verdict}}}};
  write_file_atomically(file, [&](std::ostream& s) { s << out.dump(2) << "\n"; });
}

void write_diagnosis_text(std::ostream& out, const SpecimenDiagnosis& d, const SpecimenSetup& setup) {
  out << "\nfeatures, measured against the base fit's replicates (mean ± sd; * beyond 2 sd of the specimen "
         "scatter):\n";
  for (std::size_t k = 0; k < d.base_features.size(); ++k)
    for (const auto& f : d.base_features[k]) {
      const double scale = feature_unit(f.feature) == "Pa" ? 1e-3 : 1.0;
      fmt::print(out, "  {:>8} {:<24} {:>11.4g} vs {:>11.4g} ± {:<10.3g}{}{}\n", kpa(setup.curves[k].sigma3),
                 to_string(f.feature), f.measured * scale, f.model_mean * scale, f.model_sd * scale,
                 feature_unit(f.feature) == "Pa" ? " kPa" : "    ",
                 std::isfinite(f.z) ? fmt::format(" z {:+.1f}{}", f.z, f.flagged ? " *" : "") : "");
    }
  const auto base_failures = failures(d.base.misfit);
  out << "base law beyond the specimen scatter: "
      << (base_failures.empty() ? "nowhere" : joined(base_failures)) << "\n";
  out << "\ncandidates, by their evidence (dBIC = dJ + dk ln " << d.base.misfit.terms << "; selected below "
      << kSelectionBic << "):\n";
  // Ranked by their evidence within each round.
  auto ranked = d.candidates;
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.round != b.round ? a.round < b.round : a.delta_bic < b.delta_bic;
  });
  for (const auto& r : ranked)
    fmt::print(out, "  round {} {:<26} objective {:>9.4g}  dBIC {:>+8.2f}  signature z^2 {:>8.3g}{}{}\n",
               r.round, r.effect, r.objective, r.delta_bic, r.at_top.z2,
               r.identifiable ? "" : "  not identifiable", r.selected ? "  selected" : "");
  out << "\nVerdict: " << d.verdict << "\n";
}

}  // namespace bondlab::specimen
