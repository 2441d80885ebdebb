#pragma once
// The specimen-level diagnosis as one self-contained HTML page (`diagnose --triaxial ... --html
// FILE`, common/html_report.hpp), in the style of the rod diagnosis's and of `calibrate --triaxial`'s:
// the verdict; per σ3 the measured q–ε_a and ε_v–ε_a curves with the base law's and the final
// model's mean curves, under each plot its segments coloured by their misfit in noise units (base
// and final); the candidates' table (round, objective, ΔBIC, signature, identifiable, selected,
// fitted values); and the features of each curve against both models' replicates, flagged beyond
// the specimen scatter.

#include <string>

#include "bondlab/specimen/diagnosis.hpp"
#include "bondlab/specimen/forward_model.hpp"

namespace bondlab::specimen {

[[nodiscard]] std::string specimen_diagnosis_html(const SpecimenDiagnosis& d, const SpecimenSetup& setup);

}  // namespace bondlab::specimen
