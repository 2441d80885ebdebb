#pragma once
// The rod calibration as `bondlab calibrate DATA` runs it, one call from data to results: the base
// law's staged + joint fit (calibrate.hpp), the outlier tests named (kept in the fit), the specimen
// scatter of the strengths written into the law as strength_scatter, and the law extended by effects
// refitted with the base parameters (effect_search.hpp); then its files (law.toml, report.json, the
// fitted curves, the envelope with its band, the plots).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/uncertainty.hpp"
#include "bondlab/contactlaw/effect.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::calibration {

// `--fix` items: NAME=VALUE with a unit ("R_cb=64kN", "m=1", "R_cb=inf") holds NAME there;
// NAME=FACTOR*OTHER ("R_s0=1.66*R_tb", Eq. 2) ties NAME to another parameter. Bad items throw
// InputError naming the item.
void add_fix_spec(CalibrationOptions& options, const std::string& item);

// The effects to fit with the base law: those named (comma-separated, "" none), and bond_rolling
// added when the data hold rotation tests and none of the named effects has a moment (the base law
// has none; `log` says so).
struct EffectChoice {
  std::vector<const contactlaw::Effect*> effects;
  std::string names;  // as written into the law's description
};
[[nodiscard]] EffectChoice effects_for(const Dataset& dataset, const std::string& names, std::ostream& log);

struct RodCalibration {
  CalibrationResult result;
  contactlaw::LawFile law;  // the base law, or the law with its effects when they were fitted
  nlohmann::json report;    // report.json (report.hpp), with outlier_tests, specimen_scatter, effects
  std::optional<JointFitResult> extended_fit;  // with effects
  [[nodiscard]] const JointFitResult& curves_fit() const {
    return extended_fit ? *extended_fit : result.joint;
  }
};

// Runs the whole calibration; `log` receives the summary and what each step found. A fit that ends
// in non-finite values throws InputError (its data cannot be calibrated; no law).
[[nodiscard]] RodCalibration calibrate_rod_tests(const Dataset& dataset, const CalibrationOptions& options,
                                                 const EffectChoice& effects, std::ostream& log);

// Into `dir`: law.toml, report.json, fitted_curves.csv, envelope_fit.csv, shear_peaks.csv,
// bootstrap_laws.csv (with a bootstrap), and with `plots` fitted_curves.png and envelope.png. Returns
// the names written.
std::vector<std::string> write_rod_calibration(const std::filesystem::path& dir, const Dataset& dataset,
                                               const RodCalibration& calibration, bool plots);

}  // namespace bondlab::calibration
