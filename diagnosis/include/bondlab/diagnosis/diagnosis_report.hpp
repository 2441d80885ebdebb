#pragma once
// A diagnosis as a person reads it: the text `bondlab diagnose` prints, and the CSV tables and
// PNG plots of `diagnose --out DIR` (the JSON is diagnosis_json.hpp, the HTML page diagnosis_html.hpp).

#include <filesystem>
#include <iosfwd>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/diagnosis/diagnose.hpp"

namespace bondlab::diagnosis {

// "1. How far", "2. Where", "3. Which effect" and the verdict; `measured` is the dataset as loaded
// (the outlier tests among it are named and left out of the per-test figures).
void write_text_report(std::ostream& out, const calibration::Dataset& measured, const Diagnosis& d);

// Into `dir`: diagnosis_curves.csv (measured, base and final model per sample, its branch, flagged),
// ranking.csv; with `plots` also curves.png, residuals.png, ranking.png, before_after.csv and
// before_after.png. Each file is written atomically.
void write_report_files(const std::filesystem::path& dir, const Diagnosis& d, bool plots);

}  // namespace bondlab::diagnosis
