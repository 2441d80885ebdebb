#pragma once
// The diagnosis as one self-contained HTML page (`bondlab diagnose --html FILE`): the verdict, the
// misfit before and after the selected effects, per test the measured and fitted curves with the
// flagged segments coloured by their misfit in noise units, the segments table, the ranking of the
// candidate effects at every step of the selection, the calibrated parameters with their intervals,
// and the outlier tests. Built on common/html_report.hpp and common/svg_plot.hpp.

#include <string>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/diagnosis/diagnose.hpp"

namespace bondlab::diagnosis {

// `measured`: the dataset as given (outlier tests included), for the title and the outliers.
[[nodiscard]] std::string diagnosis_html(const calibration::Dataset& measured, const Diagnosis& d);

}  // namespace bondlab::diagnosis
