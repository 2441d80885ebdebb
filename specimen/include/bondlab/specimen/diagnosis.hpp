#pragma once
// `bondlab diagnose --triaxial MEASURED.csv --campaign C.toml --free KEY=LO:HI ... --out DIR`: where
// the DEM with its base law misses measured triaxial curves beyond the scatter between replicate
// specimens, and which effect of the law is missing (docs/specimen.md, "Diagnosis").
//
// The base fit (the --free keys, as calibrate --triaxial fits them) runs in DIR/fits/base. Each
// candidate effect adds its switchable parameters (those whose declared `zero` differs from its
// `typical` value) as free keys, and is fitted with the base keys refitted, in
// DIR/fits/<model>+<effect>: generation 0 starts at the model's best with the effect off, holds the
// model's best with the effect at the top of its range (the effect's signature), and draws the others
// near the model's best in the base keys and over the whole range in the effect's. Every fit weighs
// its misfit with the base fit's noise model, so the objectives J (sums of z² terms, read as χ²)
// compare: ΔBIC = ΔJ + Δk ln n (n the z² terms). Forward selection adds the candidate of the lowest
// ΔBIC while it is below −6 ("strong" evidence, Kass & Raftery 1995: the null guard) and its signature
// exceeds the specimen scatter; a candidate whose signature stays within it on every σ3 and segment
// is "not identifiable from these data". Everything resumes like a calibration (the fits' generations).
// With `html`, the diagnosis is also written as one page (diagnosis_html.hpp).

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "bondlab/specimen/features.hpp"
#include "bondlab/specimen/fit.hpp"
#include "bondlab/specimen/free_parameter.hpp"

namespace bondlab::specimen {

inline constexpr double kSelectionBic = -6.0;  // the null guard: ΔBIC below this selects
inline constexpr double kRangeTypicals = 4.0;  // default range: zero .. zero + 4 (typical − zero)

struct SpecimenDiagnosisOptions {
  std::filesystem::path measured, campaign, out;
  std::filesystem::path html;                 // the diagnosis as one HTML page (empty: none)
  std::vector<std::string> free;              // the base fit's keys, KEY=LO:HI
  std::vector<std::string> effects;           // candidate effects; empty: every registered one
  std::vector<std::string> candidate_ranges;  // effects.NAME.PARAM=LO:HI overriding the default range
  FitOptions fit;                             // the base fit's budget, the seed, the runs' settings
  int candidate_generations = 3;              // of each candidate's fit, after its generation 0
  int max_effects = 3;                        // most effects the forward selection adds
};

// A candidate effect with the ranges of its switchable parameters (keys effects.NAME.PARAM).
struct CandidateEffect {
  std::string name;
  std::vector<FreeParameter> parameters;
  std::vector<double> zero;  // each parameter's value at which the effect vanishes
};

// InputError naming --effects or --candidate-range for an unknown effect, an effect with no
// parameter that switches it on (nothing a DEM fit could free), or a range outside its bounds.
[[nodiscard]] std::vector<CandidateEffect> candidate_effects(const std::vector<std::string>& names,
                                                             const std::vector<std::string>& ranges);

// The largest z² between two models' mean curves over the σ3 and segments of the measured curves,
// with the noise model's totals: below 1, the two differ by less than the specimen scatter.
struct Signature {
  double z2 = 0.0;
  double sigma3 = 0.0;
  campaign::TriaxialSegment segment = campaign::TriaxialSegment::all;
  bool volumetric = false;
};
[[nodiscard]] Signature signature(const std::vector<campaign::MeasuredCurve>& measured,
                                  const std::vector<CurveSet>& a, const std::vector<CurveSet>& b,
                                  const NoiseModel& noise, double residual_window);

struct CandidateResult {
  int round = 1;
  std::string effect;
  std::vector<std::string> model;  // the effects already selected, which this one is added to
  std::filesystem::path dir;
  bool ok = false;
  std::string reason;
  std::vector<std::string> keys;
  std::vector<double> values;  // the fit's best, SI
  double objective = 0.0, delta_objective = 0.0, delta_bic = 0.0;
  std::size_t extra_parameters = 0;
  Signature at_top;  // the effect at the top of its range against the model
  bool identifiable = false;
  bool selected = false;
  std::size_t evaluations = 0;
};

struct ModelState {
  std::vector<std::string> effects;  // selected, in order
  std::vector<std::string> free;     // KEY=LO:HI of its fit
  std::vector<std::string> keys;
  std::vector<double> values;
  Misfit misfit;
  std::vector<CurveSet> curves;
  KnownRuns runs;  // where its best candidate's runs are
};

struct SpecimenDiagnosis {
  ModelState base, final_model;
  NoiseModel noise;
  std::vector<CandidateResult> candidates;  // every fit, in round order
  std::vector<std::string> missing_effects, not_identifiable;
  std::vector<std::vector<FeatureComparison>> base_features, final_features;  // per measured curve
  std::string verdict;
  std::size_t dem_runs = 0;
};

// InputError for bad input (before anything is run), std::runtime_error when the base fit cannot be
// made, bondlab::Interrupted after a signal. Writes DIR/report.json; the text report to `report`.
SpecimenDiagnosis diagnose_specimens(const SpecimenDiagnosisOptions& options, std::ostream& report);

}  // namespace bondlab::specimen
