#pragma once
// What `bondlab calibrate` writes: report.json, the fitted law file and the summary on stdout.
//
// report.json:
//   {"parameters": {NAME: {"value", "unit", "stderr", "ci95": [lo, hi], "at_bound", "fixed",
//                          "identified", "note", "stderr_test_clustered", "ci95_dof"}},
//                                                              stderr/ci95 null when not estimated
//    "correlation": {"names": [...], "matrix": [[...]], "strongly_correlated": [{"pair", "rho"}]},
//    "rmse_N": {"overall": x, "per_test": {test_id: x}},
//    "noise_N": {test_id: σ}, "stages": {...}, "fit": {log_likelihood, aic, bic, ...},
//    "bootstrap": {...} (with --bootstrap)}

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::calibration {

[[nodiscard]] nlohmann::json report_json(const Dataset& dataset, const CalibrationResult& result);
// The law file of the fitted parameters, with provenance (data file, RMSE, date-free).
[[nodiscard]] contactlaw::LawFile fitted_law_file(const Dataset& dataset, const CalibrationResult& result);
// Human-readable: stages, parameter table with intervals, correlations, flags, RMSE per test.
void print_summary(std::ostream& out, const Dataset& dataset, const CalibrationResult& result);

}  // namespace bondlab::calibration
