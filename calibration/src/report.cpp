#include "bondlab/calibration/report.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;
using nlohmann::json;

namespace {

json number_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::string format(double v, int precision = 4) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", v, precision);
}

json parameters_json(const CalibrationResult& result) {
  json parameters = json::object();
  for (const auto& e : result.uncertainty.parameters) {
    json p;
    p["value"] = std::isfinite(e.value) ? json(e.value) : json("inf");
    p["unit"] = e.unit;
    p["stderr"] = number_or_null(e.standard_error);
    const std::size_t i = result.joint.index(e.name);
    p["stderr_test_clustered"] =
        e.standard_error ? json(result.joint.sandwich_standard_error[i]) : json(nullptr);
    p["ci95_dof"] = e.standard_error ? json(e.degrees_of_freedom) : json(nullptr);
    p["ci95"] = e.ci95_low ? json::array({*e.ci95_low, *e.ci95_high}) : json(nullptr);
    p["at_bound"] = e.at_bound;
    p["fixed"] = e.fixed;
    p["identified"] = e.identified;
    p["note"] = e.note;
    parameters[e.name] = p;
  }
  return parameters;
}

json correlation_json(const Uncertainty& u) {
  json matrix = json::array();
  const std::size_t k = u.correlation_names.size();
  for (std::size_t a = 0; a < k; ++a) {
    json row = json::array();
    for (std::size_t b = 0; b < k; ++b) row.push_back(u.correlation[a * k + b]);
    matrix.push_back(row);
  }
  json strong = json::array();
  for (const auto& pair : u.strongly_correlated)
    strong.push_back({{"pair", {pair.first, pair.second}}, {"rho", pair.correlation}});
  return {{"names", u.correlation_names}, {"matrix", matrix}, {"strongly_correlated", strong}};
}

// Stage 1: each test's features and branches, the staged parameters and why some were held.
json stages_json(const Dataset& dataset, const CalibrationResult& result) {
  json stages = json::object();
  json tests = json::array();
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const auto& a = result.staged.tests[t];
    json branches = json::object();
    for (const auto& b : a.segments.branches())
      branches[std::string(b.name())] = {b.range.begin, b.range.end};
    tests.push_back(
        {{"test_id", test.id()},
         {"type", std::string(cl::to_string(test.type()))},
         {"normal_force_N", test.normal_force()},
         {"samples", test.size()},
         {"stiffness_N_per_m", a.features.stiffness},
         {"has_peak", a.features.has_peak},
         {"peak_N", a.features.peak_force},
         {"residual_N", a.features.has_residual ? json(a.features.residual_force) : json(nullptr)},
         {"noise_N", a.features.noise},
         {"branches", branches}});
  }
  stages["per_test"] = tests;
  json staged = json::object();
  for (const auto name : cl::kParameterNames) {
    const double v = cl::get_parameter(result.staged.parameters, name);
    staged[std::string(name)] = std::isfinite(v) ? json(v) : json("inf");
  }
  stages["staged_parameters"] = staged;
  json held = json::object();
  for (const auto& [name, why] : result.staged.held) held[name] = why;
  stages["held"] = held;
  return stages;
}

json fit_json(const CalibrationResult& result) {
  const auto& j = result.joint;
  return {{"converged", j.converged},
          {"message", j.message},
          {"iterations", j.iterations},
          {"samples", j.sample_count},
          {"peak_features", j.peak_count},
          {"free_parameters", j.free_count},
          {"curve_variance_factor", j.curve_scale * j.curve_scale},
          {"peak_variance_factor", j.peak_scale * j.peak_scale},
          {"log_likelihood", j.log_likelihood},
          {"aic", j.aic},
          {"bic", j.bic},
          {"seconds", result.seconds}};
}

// The bootstrap's mean, standard error and interval of each free parameter.
json bootstrap_json(const BootstrapResult& b, const JointFitResult& j) {
  json out = json::object();
  for (std::size_t i = 0; i < b.names.size(); ++i) {
    if (j.parameters[i].fixed) continue;
    out[b.names[i]] = {
        {"mean", b.mean[i]}, {"stderr", b.standard_error[i]}, {"ci95", {b.ci95_low[i], b.ci95_high[i]}}};
  }
  return {{"replicates", b.replicates}, {"failed", b.failed}, {"parameters", out}};
}

}  // namespace

json report_json(const Dataset& dataset, const CalibrationResult& result) {
  json report;
  report["source"] = dataset.source;
  report["parameters"] = parameters_json(result);
  report["correlation"] = correlation_json(result.uncertainty);
  json per_test = json::object();
  json noise = json::object();
  for (std::size_t t = 0; t < result.joint.tests.size(); ++t) {
    per_test[result.joint.tests[t].test_id] = result.joint.tests[t].rmse;
    noise[result.joint.tests[t].test_id] = result.staged.tests[t].features.noise;
  }
  report["rmse_N"] = {{"overall", result.joint.rmse}, {"per_test", per_test}};
  report["noise_N"] = noise;
  report["stages"] = stages_json(dataset, result);
  report["fit"] = fit_json(result);
  if (!dataset.unknown_columns.empty()) {
    json unknown = json::array();
    for (const auto& c : dataset.unknown_columns) unknown.push_back({{"name", c.name}, {"column", c.column}});
    report["unknown_columns"] = unknown;
  }
  report["degenerate"] = result.degenerate;
  if (result.bootstrap) report["bootstrap"] = bootstrap_json(*result.bootstrap, result.joint);
  return report;
}

cl::LawFile fitted_law_file(const Dataset& dataset, const CalibrationResult& result) {
  cl::LawFile law;
  law.name = "calibrated";
  law.description = "Base law fitted by bondlab calibrate to " + dataset.source;
  law.parameters = result.parameters;
  law.provenance["data"] = dataset.source;
  law.provenance["tests"] = std::to_string(dataset.tests.size());
  law.provenance["samples"] = std::to_string(dataset.sample_count());
  law.provenance["rmse_N"] = format(result.joint.rmse, 6);
  std::string held;
  for (const auto& e : result.uncertainty.parameters) {
    if (!e.identified) held += (held.empty() ? "" : ", ") + e.name;
  }
  law.provenance["not_estimated"] = held.empty() ? "none" : held;
  return law;
}

void print_summary(std::ostream& out, const Dataset& dataset, const CalibrationResult& result) {
  out << "bondlab calibrate: " << dataset.source << ": " << dataset.tests.size() << " tests, "
      << dataset.sample_count() << " samples";
  // A rotation test is fitted as one view per measured channel (dataset.hpp).
  const auto views = std::count_if(dataset.tests.begin(), dataset.tests.end(),
                                   [](const MeasuredTest& t) { return t.is_rotation_test(); });
  if (views > 0) out << " (" << views << " of them views of rotation tests: shear force or moment)";
  out << "\n";
  for (const auto& c : dataset.unknown_columns) {
    out << "  note: unknown column '" << c.name << "' (column " << c.column << ") kept as metadata\n";
  }
  out << "\nstage 1 - per test\n";
  out << "  test          type         F_n [kN]  samples  k [N/m]     peak [N]   residual [N]  noise [N]\n";
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const auto& f = result.staged.tests[t].features;
    fmt::print(out, "  {:<13} {:<12} {:>8.3g}  {:7}  {:<10.4g}  {:<9}  {:<12}  {:.3g}\n", test.id(),
               cl::to_string(test.type()), test.normal_force() / 1e3, test.size(), f.stiffness,
               f.has_peak ? format(f.peak_force, 5) : "-", f.has_residual ? format(f.residual_force, 4) : "-",
               f.noise);
  }
  out << "\nstage 2 - across tests (start of the joint fit)\n  ";
  for (const auto name : cl::kParameterNames)
    out << name << " = " << format(cl::get_parameter(result.staged.parameters, name)) << "  ";
  out << "\n";
  for (const auto& [name, why] : result.staged.held) out << "  " << name << ": " << why << "\n";
  const auto& j = result.joint;
  out << "\nstage 3 - joint refinement: " << (j.converged ? "converged" : "NOT converged") << ", "
      << j.iterations << " iterations, " << j.free_count << " free parameters, " << j.peak_count
      << " peak features\n";
  out << "  RMSE " << format(j.rmse) << " N overall; variance factors: curves "
      << format(j.curve_scale * j.curve_scale, 3) << ", peaks " << format(j.peak_scale * j.peak_scale, 3)
      << "; log L = " << format(j.log_likelihood, 8) << ", AIC = " << format(j.aic, 8)
      << ", BIC = " << format(j.bic, 8) << "\n";
  out << "\nparameters (standard error: the larger of ceres::Covariance, scaled by the residual variances, "
         "and the "
         "test-clustered sandwich; 95 % interval with a t quantile over the informing tests)\n";
  out << "  name   value         stderr       95 % interval               \n";
  for (const auto& e : result.uncertainty.parameters) {
    const std::string interval =
        e.ci95_low ? "[" + format(*e.ci95_low, 5) + ", " + format(*e.ci95_high, 5) + "]" : "-";
    fmt::print(out, "  {:<5}  {:<12}  {:<11}  {:<26} {}{}\n", e.name, format(e.value, 6),
               e.standard_error ? format(*e.standard_error, 3) : "-", interval,
               e.unit.empty() ? "" : "[" + e.unit + "] ", e.note);
  }
  if (!result.uncertainty.strongly_correlated.empty()) {
    out << "  strongly correlated:";
    for (const auto& pair : result.uncertainty.strongly_correlated) {
      out << " " << pair.first << "-" << pair.second << " (rho = " << format(pair.correlation, 3) << ")";
    }
    out << "\n";
  }
  for (const auto& note : result.degenerate) out << "  degenerate: " << note << "\n";
  if (result.bootstrap) {
    const auto& b = *result.bootstrap;
    out << "\nbootstrap over tests: " << b.replicates << " resamples (" << b.failed << " failed)\n";
    for (std::size_t i = 0; i < b.names.size(); ++i) {
      if (j.parameters[i].fixed) continue;
      out << "  " << std::left << std::setw(5) << b.names[i] << "  stderr " << format(b.standard_error[i], 3)
          << "  95 % [" << format(b.ci95_low[i], 5) << ", " << format(b.ci95_high[i], 5) << "]\n";
    }
  }
  out << "\nRMSE per test [N]:";
  for (const auto& t : j.tests) out << " " << t.test_id << " " << format(t.rmse, 3);
  out << "\ncalibration took " << format(result.seconds, 3) << " s\n";
}

}  // namespace bondlab::calibration
