#include "bondlab/diagnosis/diagnosis_json.hpp"

namespace bondlab::diagnosis {

namespace cl = bondlab::contactlaw;

nlohmann::json to_json(const SegmentStats& s) {
  return {{"test_type", cl::to_string(s.test_type)},
          {"channel", s.moment ? "moment_Nm" : "force_N"},
          {"normal_force_N", s.normal_force},
          {"branch", cl::to_string(s.branch)},
          {"n", s.n},
          {"rmse_N", s.rmse},
          {"bias_N", s.bias},
          {"systematic", s.systematic},
          {"tests", s.tests},
          {"noise_N", s.noise},
          {"rmse_in_noise", s.rmse_in_noise()},
          {"runs_z", s.runs_z},
          {"consistency_t", s.consistency_t},
          {"description", describe(s)}};
}

namespace {
nlohmann::json params_of(const ModelFit& model) {
  nlohmann::json params = nlohmann::json::object();
  for (std::size_t i = 0; i < model.fit.parameters.size(); ++i)
    params[model.fit.parameters[i].name] = model.fit.values[i];
  return params;
}

nlohmann::json candidate_json(const Candidate& c) {
  nlohmann::json removed = nlohmann::json::object();
  for (const auto& [label, share] : c.removed) removed[label] = share;
  nlohmann::json effect_params = nlohmann::json::object();
  const std::string prefix = std::string(c.effect->name()) + ".";
  for (std::size_t i = 0; i < c.model.fit.parameters.size(); ++i) {
    const auto& name = c.model.fit.parameters[i].name;
    if (name.starts_with(prefix)) effect_params[name.substr(prefix.size())] = c.model.fit.values[i];
  }
  nlohmann::json where = nullptr;
  if (c.where_they_differ) {
    const auto& w = *c.where_they_differ;
    where = {{"segments", w.segments},
             {"samples", w.samples},
             {"n_effective", w.n_effective},
             {"sse_candidate", w.sse_candidate},
             {"sse_refitted", w.sse_simpler},
             {"delta_bic", w.delta_bic},
             {"supported", c.supported_where_they_differ}};
  }
  return {{"effect", c.effect->name()},
          {"description", c.effect->description()},
          {"delta_bic", c.delta_bic},
          {"delta_aic", c.delta_aic},
          {"rmse_N", c.model.rmse},
          {"params", effect_params},
          {"rmse_in_noise", c.model.rmse_in_noise},
          {"supported", c.supported},
          {"explained_share", c.explained},
          {"flagged_excess_before", c.flagged_before},
          {"flagged_excess_after", c.flagged_after},
          {"removed_per_segment", removed},
          {"where_they_differ", where},
          {"converged", c.model.fit.converged},
          {"iterations", c.model.fit.iterations},
          {"solver_message", c.model.fit.message},
          {"all_params", params_of(c.model)}};
}
}  // namespace

nlohmann::json to_json(const Diagnosis& d) {
  nlohmann::json out;
  out["base"] = {{"rmse_N", d.base.rmse},
                 {"noise_N", d.noise_rms},
                 {"rmse_in_noise", d.base.rmse_in_noise},
                 {"params", params_of(d.base)},
                 {"per_test", nlohmann::json::object()}};
  for (std::size_t t = 0; t < d.base.fit.tests.size(); ++t) {
    const auto& test = d.base.fit.tests[t];
    const double rmse = d.base.test_rmse[t];
    out["base"]["per_test"][test.test_id] = {{"rmse_N", rmse},
                                             {"noise_N", d.noise[t]},
                                             {"rmse_in_noise", test.sigma > 0 ? rmse / test.sigma : 0.0}};
  }
  out["segments"] = nlohmann::json::array();
  for (const auto& s : d.base.segments) out["segments"].push_back(to_json(s));
  out["candidates"] = nlohmann::json::array();
  if (!d.steps.empty()) {
    for (const auto& c : d.steps.front().candidates) out["candidates"].push_back(candidate_json(c));
  }
  out["steps"] = nlohmann::json::array();
  for (const auto& step : d.steps) {
    nlohmann::json s = {{"chosen", step.chosen ? nlohmann::json(step.candidates[*step.chosen].effect->name())
                                               : nlohmann::json(nullptr)},
                        {"candidates", nlohmann::json::array()}};
    for (const auto& c : step.candidates) s["candidates"].push_back(candidate_json(c));
    out["steps"].push_back(s);
  }
  out["patterns"] = d.patterns;
  out["outlier_tests"] = nlohmann::json::array();
  for (const auto& o : d.outliers) {
    out["outlier_tests"].push_back({{"test_id", o.test_id},
                                    {"feature", o.feature},
                                    {"value", o.value},
                                    {"replicates_median", o.replicates},
                                    {"reference", o.reference},
                                    {"deviation", o.deviation},
                                    {"robust_z", o.robust_z},
                                    {"replicate_scatter", o.scatter},
                                    {"description", o.describe()}});
  }
  out["outliers_kept"] = nullptr;
  if (d.outliers_kept) {
    const auto& kept = *d.outliers_kept;
    nlohmann::json shifts = nlohmann::json::array();
    for (const auto& shift : kept.shifts) {
      shifts.push_back({{"name", shift.name},
                        {"unit", shift.unit},
                        {"without", shift.without},
                        {"with", shift.with},
                        {"stderr_without", shift.standard_error ? nlohmann::json(*shift.standard_error)
                                                                : nlohmann::json(nullptr)}});
    }
    out["outliers_kept"] = {{"missing_effects", kept.missing_effects},
                            {"degenerate", kept.degenerate},
                            {"base_rmse_N", kept.base_rmse},
                            {"noise_N", kept.noise_rms},
                            {"parameter_shifts", shifts}};
  }
  out["peak_replicate_scatter"] = d.peak_scatter;
  out["degenerate"] = d.degenerate;
  nlohmann::json unexplained = nlohmann::json::array();
  for (const auto& s : d.unexplained) unexplained.push_back(to_json(s));
  out["final"] = {{"effects", d.missing_effects},
                  {"rmse_N", d.final_model.rmse},
                  {"rmse_in_noise", d.final_model.rmse_in_noise},
                  {"params", params_of(d.final_model)}};
  std::vector<std::string> outlier_ids;
  for (const auto& o : d.outliers) outlier_ids.push_back(o.test_id);
  out["verdict"] = {{"missing_effects", d.missing_effects},
                    {"unexplained_segments", unexplained},
                    {"outlier_tests", outlier_ids},
                    {"text", d.verdict}};
  out["seconds"] = d.seconds;
  out["samples_measured"] = d.samples_measured;
  out["samples_compared"] = d.samples_compared;
  out["stride"] = d.stride;
  return out;
}

}  // namespace bondlab::diagnosis
