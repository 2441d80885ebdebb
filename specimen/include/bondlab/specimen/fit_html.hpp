#pragma once
// The specimen-level fit as one self-contained HTML page (`calibrate --triaxial ... --html FILE`,
// common/html_report.hpp): per σ3 the measured, start-point and fitted q–ε_a and ε_v–ε_a curves,
// under each plot its misfit segments coloured by their misfit in noise units (z = √z², start point
// and fitted), the fitted values with their 95 % intervals, the rmse per segment before and after,
// and the search's history (every candidate's objective, the best of each generation).

#include <string>
#include <vector>

#include "bondlab/specimen/fit.hpp"
#include "bondlab/specimen/forward_model.hpp"
#include "bondlab/specimen/uncertainty.hpp"

namespace bondlab::specimen {

struct FitPage {
  const SpecimenSetup& setup;
  const FitResult& fit;
  const Estimates& estimates;
  const std::vector<CurveSet>& start_curves;   // the start point's runs, per measured curve
  const std::vector<CurveSet>& fitted_curves;  // the fitted point's
  const Misfit& start;
  const Misfit& fitted;
  std::string fitted_note;  // when the fitted point's campaign failed (its stand-in is said)
};

[[nodiscard]] std::string specimen_fit_html(const FitPage& page);

}  // namespace bondlab::specimen
