#pragma once
// `bondlab calibrate --triaxial MEASURED.csv --campaign C.toml --free KEY=LO:HI ... --out DIR`: the
// whole specimen-level calibration (docs/specimen.md). DIR gets generations/NNN/ (one campaign per
// generation, resumable), fitted/ (the campaign at the fitted values, with the measured curves
// overlaid on its figures), and, committed together once the fit is done: report.json (the rod
// calibration's shape: parameters.<key>.estimate/.value, .ci95), law.toml, fitted_campaign.toml
// (the campaign settings that reproduce the fit), history.csv (every candidate of every
// generation), rmse_segments.csv (per σ3 and segment, at the start point and fitted), curves.csv
// and the figures fitted_curves.png and history.png; with `html`, the fit as one HTML page
// (fit_html.hpp), written after them.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "bondlab/specimen/fit.hpp"

namespace bondlab::specimen {

struct CalibrationOptions {
  std::filesystem::path measured, campaign, out;
  std::vector<std::string> free;  // KEY=LO:HI
  FitOptions fit;
  bool plots = true;
  std::filesystem::path html;  // the fit as one HTML page (checked before the fit), or empty
};

struct CalibrationSummary {
  std::vector<std::string> keys;
  std::vector<double> estimate, low95, high95;
  double objective_start = 0.0, objective_fitted = 0.0;
  std::size_t dem_runs = 0, failed_candidates = 0;
};

// InputError for bad input (before anything is written), std::runtime_error when the fit cannot
// be made (the start point or every candidate failed), bondlab::Interrupted after a signal.
CalibrationSummary calibrate_specimens(const CalibrationOptions& options, std::ostream& report);

}  // namespace bondlab::specimen
