#include "bondlab/calibration/rod_calibration.hpp"

#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "bondlab/calibration/effect_search.hpp"
#include "bondlab/calibration/outliers.hpp"
#include "bondlab/calibration/report.hpp"
#include "bondlab/calibration/rotation_fit.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {

units::Dimension dimension_of(std::string_view name) {
  if (name.starts_with("k_")) return units::Dimension::stiffness;
  if (name.starts_with("R_")) return units::Dimension::force;
  return units::Dimension::dimensionless;
}

// NAME=FACTOR*OTHER (or FACTOR written before OTHER, "1.66R_tb"): the tie, when `value` ends in a
// parameter's name.
bool add_tie(CalibrationOptions& options, const std::string& item, const std::string& name,
             const std::string& value) {
  for (const auto other : cl::kParameterNames) {
    if (value.size() <= other.size() || !value.ends_with(other)) continue;
    std::string factor = value.substr(0, value.size() - other.size());
    while (!factor.empty() && (factor.back() == '*' || factor.back() == ' ')) factor.pop_back();
    const auto number = factor.empty() ? std::optional<double>(1.0) : units::parse_number(factor);
    if (!number) throw InputError("--fix " + item + ": expected NAME=VALUE or NAME=FACTOR*OTHER");
    options.tie[name] = {std::string(other), *number};
    return true;
  }
  return false;
}

// A fit that ends in NaN or infinity (data of absurd magnitude) has calibrated nothing: no law file.
void require_finite_fit(const Dataset& dataset, const CalibrationResult& result) {
  std::string bad;
  for (const auto name : cl::kParameterNames) {
    const double value = cl::get_parameter(result.parameters, name);
    const bool allowed_infinite = name == "R_cb" && value == std::numeric_limits<double>::infinity();
    if (!std::isfinite(value) && !allowed_infinite)
      bad += " " + std::string(name) + " = " + std::to_string(value);
  }
  if (!std::isfinite(result.joint.rmse)) bad += " rmse = " + std::to_string(result.joint.rmse);
  if (!std::isfinite(result.joint.aic)) bad += " AIC = " + std::to_string(result.joint.aic);
  if (!bad.empty()) {
    throw InputError(
        {dataset.source, 0, 0},
        "the fit produced non-finite values (" + bad.substr(1) +
            "): these data cannot be calibrated; check their units and magnitudes. No law written");
  }
}

// Tests that disagree with their replicates are named, not dropped: the calibration is of the data
// as given (`bondlab diagnose` leaves them out of its search).
void name_outliers(const Dataset& dataset, RodCalibration& c, std::ostream& log) {
  c.report["outlier_tests"] = nlohmann::json::array();
  for (const auto& outlier : find_outliers(dataset, c.result.staged.tests)) {
    log << "outlier test (kept in the fit; check the specimen): " << outlier.describe() << "\n";
    c.report["outlier_tests"].push_back({{"test_id", outlier.test_id},
                                         {"feature", outlier.feature},
                                         {"deviation", outlier.deviation},
                                         {"robust_z", outlier.robust_z},
                                         {"description", outlier.describe()}});
  }
}

// The scatter of the strengths between replicate specimens (the peaks' pooled relative scatter,
// robust to a defective specimen) goes into the law as strength_scatter, lognormal with that cv:
// the DEM's bonds then scatter as the rods did. Without replicates nothing is written.
void add_specimen_scatter(const Dataset& dataset, RodCalibration& c, std::ostream& log) {
  const double cv = replicate_scatter(dataset, c.result.staged.tests, "peak");
  if (!(cv > 0.0) || c.law.effects.count("strength_scatter")) return;
  const double written = std::min(cv, 3.0);  // the effect's bound
  c.law.effects["strength_scatter"] = {{"distribution", 0.0}, {"cv", written}, {"seed", 1.0}};
  c.law.provenance["strength_scatter"] =
      "cv = the replicate specimens' pooled relative scatter of the peak strengths (robust, calibrate)";
  c.report["specimen_scatter"] = {
      {"peak_cv", cv},
      {"written_as", "strength_scatter: lognormal, cv " + std::to_string(written)},
      {"definition",
       "pooled relative scatter of the peak strengths between replicate specimens "
       "(1.4826 x the median relative deviation from each condition's mean)"}};
  log << "specimen scatter of the strengths: cv " << cv
      << " (replicates), written to law.toml as strength_scatter (lognormal; rodtest --specimens N "
         "draws N specimens, the DEM one strength per bond)\n";
}

// The law carries the doubts about its data: it is not presented as calibrated without them.
void record_data_warnings(const Dataset& dataset, RodCalibration& c) {
  if (dataset.warnings.empty()) return;
  c.report["warnings"] = dataset.warnings;
  std::string joined;
  for (const auto& warning : dataset.warnings) joined += (joined.empty() ? "" : "; ") + warning;
  c.law.provenance["data_warnings"] = joined;
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

// The effect parameters' estimates, printed as a table and kept for report.json.
nlohmann::json report_effect_parameters(const Uncertainty& uncertainty, std::ostream& log) {
  nlohmann::json effect_json = nlohmann::json::object();
  for (const auto& p : uncertainty.parameters) {
    if (p.standard_error && p.ci95_low && p.ci95_high) {
      fmt::print(log, "  {:<34} {:<14.6g} ± {:<10.3g} 95 % [{:.6g}, {:.6g}] {}\n", p.name, p.value,
                 *p.standard_error, *p.ci95_low, *p.ci95_high, p.unit);
    } else if (p.standard_error) {
      fmt::print(log, "  {:<34} {:<14.6g} ± {:.3g}\n", p.name, p.value, *p.standard_error);
    } else {
      fmt::print(log, "  {:<34} {:<14.6g} (not estimated)\n", p.name, p.value);
    }
    if (p.name.find('.') == std::string::npos) continue;  // a base parameter: in "parameters"
    effect_json[p.name] = {{"value", p.value},
                           {"unit", p.unit},
                           {"stderr", optional_json(p.standard_error)},
                           {"ci95", {optional_json(p.ci95_low), optional_json(p.ci95_high)}},
                           {"note", p.note}};
  }
  return effect_json;
}

// The base law extended by the effects, refitted together (docs/effects.md); bond_rolling starts
// from what the torsion curves say by themselves (rotation_fit.hpp).
void fit_effects(const Dataset& dataset, const EffectChoice& choice, RodCalibration& c, std::ostream& log) {
  std::vector<std::vector<double>> starts(choice.effects.size());
  for (std::size_t e = 0; e < choice.effects.size(); ++e) {
    if (choice.effects[e]->name() != "bond_rolling") continue;
    if (auto staged = staged_rolling(dataset, c.result.staged.tests, c.result.parameters.R_tb))
      starts[e] = std::move(*staged);
  }
  const auto extended = fit_with_effects(dataset, c.result, choice.effects, {}, starts);
  c.extended_fit = extended.fit;
  auto uncertainty = summarise_uncertainty(extended.fit);
  widen_rolling_to_profile(dataset, c.result.staged.tests, extended.fit, uncertainty);
  log << "\nwith effects (base parameters refitted with them): rmse " << c.result.joint.rmse << " N -> "
      << extended.fit.rmse << " N\n";
  c.report["effects"] = report_effect_parameters(uncertainty, log);
  c.report["rmse_N"]["with_effects"] = extended.fit.rmse;
  c.law.parameters = extended.parameters;
  c.law.effects = cl::effects_table(extended.effects);
  c.law.description += " + effects: " + choice.names;
}

}  // namespace

void add_fix_spec(CalibrationOptions& options, const std::string& item) {
  const auto equals = item.find('=');
  if (equals == std::string::npos) throw InputError("--fix: expected NAME=VALUE, got '" + item + "'");
  const std::string name = item.substr(0, equals);
  const std::string value = item.substr(equals + 1);
  if (add_tie(options, item, name, value)) return;
  // "inf" has no unit: R_cb = inf means the bond never crushes.
  options.fix[name] = value == "inf" ? std::numeric_limits<double>::infinity()
                                     : units::parse_quantity(value, dimension_of(name));
  if (const auto problem = cl::implausible_parameter(name, options.fix[name])) {
    throw InputError({"--fix " + item, 0, 0}, *problem);
  }
}

EffectChoice effects_for(const Dataset& dataset, const std::string& names, std::ostream& log) {
  EffectChoice choice{{}, names};
  for (const auto& name : cl::parse_effect_list(names, "--effects"))
    choice.effects.push_back(cl::EffectRegistry::instance().find(name));
  const bool any_rotation = std::any_of(choice.effects.begin(), choice.effects.end(),
                                        [](const cl::Effect* e) { return e->uses_rotation(); });
  if (has_rotation_tests(dataset) && !any_rotation) {
    // The base law has no moment: fitted alone it would leave every moment unexplained and its
    // parameters nothing to say about them. Rotation data ask for the rolling direction; the
    // complete model's bond_rolling is the paper's (--effects rolling_friction,... to choose another).
    choice.effects.push_back(cl::EffectRegistry::instance().find("bond_rolling"));
    choice.names += std::string(choice.names.empty() ? "" : ",") + "bond_rolling";
    log << "the data hold rotation tests: the law is fitted with bond_rolling (the base law has no moment)\n";
  }
  return choice;
}

RodCalibration calibrate_rod_tests(const Dataset& dataset, const CalibrationOptions& options,
                                   const EffectChoice& effects, std::ostream& log) {
  RodCalibration c{calibrate(dataset, options), {}, {}, std::nullopt};
  require_finite_fit(dataset, c.result);
  print_summary(log, dataset, c.result);
  c.law = fitted_law_file(dataset, c.result);
  c.report = report_json(dataset, c.result);
  name_outliers(dataset, c, log);
  // The effects first: their table replaces the law's, and the specimen scatter joins it after.
  if (!effects.effects.empty()) fit_effects(dataset, effects, c, log);
  add_specimen_scatter(dataset, c, log);
  record_data_warnings(dataset, c);
  return c;
}

}  // namespace bondlab::calibration
