#pragma once
// The specimen diagnosis's verdict, report.json and text report (private to bondlab::specimen).
#include <filesystem>
#include <iosfwd>
#include <vector>

#include "bondlab/specimen/diagnosis.hpp"

namespace bondlab::specimen {

// A segment's misfit beyond the specimen scatter counts as a failure of the model: z² > 4 (z > 2).
inline constexpr double kFailureZ2 = 4.0;

// A model's segment beyond the specimen scatter, in q or in ε_v.
struct ScatterFailure {
  double sigma3 = 0.0;
  campaign::TriaxialSegment segment = campaign::TriaxialSegment::all;
  bool volumetric = false;
  double z = 0.0;
};
// Every failure of the misfit's segments (the whole curves' rows left out), in the misfit's order.
[[nodiscard]] std::vector<ScatterFailure> beyond_scatter(const Misfit& m);

// Fills in the features, the effects not identifiable, the DEM run count and the verdict.
void finish_diagnosis(SpecimenDiagnosis& d, const SpecimenSetup& setup, std::size_t evaluations);
void write_diagnosis_json(const std::filesystem::path& file, const SpecimenDiagnosis& d,
                          const SpecimenSetup& setup);
void write_diagnosis_text(std::ostream& out, const SpecimenDiagnosis& d, const SpecimenSetup& setup);

}  // namespace bondlab::specimen
