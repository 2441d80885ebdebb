#pragma once
// bondlab's diagnosis: fit the base law, say how far and where it misses the measurements, and
// which effect from the registry is missing — or that none is supported, or that none explains it.
//
//   how far  — rmse per test and overall, in N and in units of the measurement noise;
//   where    — segment_statistics (segment_stats.hpp), worst first, with plain sentences;
//   which    — every registered effect fitted as a nested extension (base parameters refitted with
//              it), ranked by ΔBIC/ΔAIC, with the share of each flagged segment's excess error it
//              removes; greedy forward selection adds effects while one is still clearly supported.
//
// Model comparison must not mistake correlated residuals for evidence. Specimen scatter leaves
// smooth, strongly autocorrelated residuals in every test; a likelihood that counts each sample as
// independent would "find" an effect in any dataset. The criteria therefore use an effective sample
// size per test, n_eff = n (1 − ρ)/(1 + ρ) with ρ the lag-1 autocorrelation of the richer model's
// normalised residuals, in a Gaussian likelihood of the noise-weighted residuals. An effect is selected only
// when it is clearly supported (ΔBIC ≤ −10) *and* explains a flagged segment (removes ≥ 80 % of its excess
// error over noise) without making the flagged error as a whole worse — or, for effects that the base
// parameters partly absorb so that no segment stands out, when the evidence is overwhelming
// (ΔBIC ≤ −100) and no flagged segment gets worse — and removes at least `min_removed_share` of the
// flagged error as a whole; or, failing that, when it also wins where it and the model it extends
// differ, against that model refitted on just those segments (where_they_differ.hpp), and leaves no
// flagged segment worse (an effect the base parameters absorb elsewhere, next to a flagged error that
// belongs to another effect). The strength envelope enters as segments of
// its own (segment_stats.hpp, "envelope_peak"), one number per test. Tests that disagree with what the
// other tests predict for them are found first (calibration/outliers.hpp), named and left out; the same
// diagnosis with them kept says how the result would change (Diagnosis::outliers_kept). Densely logged tests
// are first thinned to an ordinary resolution (calibration/decimate.hpp), so that the logging rate does not
// change the verdict.

#include <optional>
#include <string>
#include <vector>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/decimate.hpp"
#include "bondlab/calibration/effect_search.hpp"
#include "bondlab/calibration/outliers.hpp"
#include "bondlab/diagnosis/segment_stats.hpp"
#include "bondlab/diagnosis/where_they_differ.hpp"

namespace bondlab::diagnosis {

struct DiagnoseOptions {
  std::vector<std::string> effects;  // empty: every registered effect
  calibration::CalibrationOptions calibration;
  double support_delta_bic = -10.0;        // "clearly supported"
  double explains_fraction = 0.8;          // share of a flagged segment's excess error removed
  double overwhelming_delta_bic = -100.0;  // selected without explaining a flagged segment
  // An effect is named as missing only if it removes at least this share of the flagged error (the
  // excess over noise summed over every flagged segment, envelope segments included).
  double min_removed_share = 0.1;
  // Forward selection goes on while another effect is supported, up to this many.
  int max_effects = 6;
  // A final misfit at least this many noise σ (the dataset's rms noise) with a flagged segment left is
  // said in the verdict: "still unexplained: ...".
  double far_above_noise = 2.0;
  // Tests with at least twice this many samples are thinned to about this many before anything is
  // compared (calibration/decimate.hpp).
  std::size_t comparison_samples_per_test = calibration::kComparisonSamplesPerTest;
  SegmentThresholds thresholds;
};

struct ModelFit {
  std::vector<const contactlaw::Effect*> effects;  // empty: the base law
  calibration::JointFitResult fit;
  std::vector<SegmentStats> segments;
  double rmse = 0.0;              // [N], over the samples compared (those caught between branches left out)
  double rmse_in_noise = 0.0;     // rms of residual/σ
  std::vector<double> test_rmse;  // per test, over the same samples [N]
  double log_likelihood = 0.0;    // effective-sample-size likelihood (see above)
  double n_effective = 0.0;
};

struct Candidate {
  const contactlaw::Effect* effect = nullptr;
  ModelFit model;          // base (or the selected set) + this effect
  double delta_bic = 0.0;  // vs the model it extends (< 0: supported)
  double delta_aic = 0.0;
  double explained = 0.0;                            // best share of a flagged segment's excess removed
  double flagged_before = 0.0, flagged_after = 0.0;  // excess error over the flagged segments
  bool supported = false;
  std::vector<std::pair<std::string, double>> removed;  // flagged segment label -> share removed
  // A candidate the evidence supports (ΔBIC ≤ support_delta_bic) but the flagged segments do not is
  // weighed where it and the model it extends differ, against that model refitted there
  // (where_they_differ.hpp); supported when it wins there too and leaves no flagged segment worse.
  std::optional<Disagreement> where_they_differ;
  bool supported_where_they_differ = false;
};

struct SelectionStep {
  std::vector<Candidate> candidates;  // ranked, best first
  std::optional<std::size_t> chosen;  // index into candidates
};

// How the result changes when the outlier tests are kept: the same diagnosis on the dataset as given.
struct ParameterShift {
  std::string name, unit;
  double without = 0.0;                  // calibrated without the outliers
  double with = 0.0;                     // ... with them
  std::optional<double> standard_error;  // of `without`
};
struct OutliersKept {
  std::vector<std::string> missing_effects;
  std::vector<std::string> degenerate;
  double base_rmse = 0.0;  // [N]
  double noise_rms = 0.0;  // [N]
  // Base parameters that move by more than kShiftStandardErrors standard errors (or, without one,
  // by more than kShiftShare of their value).
  std::vector<ParameterShift> shifts;
};
inline constexpr double kShiftStandardErrors = 2.0;
inline constexpr double kShiftShare = 0.05;

struct Diagnosis {
  // Densely logged tests are compared on every `stride`-th sample (calibration/decimate.hpp):
  // `samples_compared` of the `samples_measured` samples; stride 1 when nothing was thinned.
  std::size_t samples_measured = 0;
  std::size_t samples_compared = 0;
  std::size_t stride = 1;  // the largest stride over the tests
  // Tests that disagree with the others (calibration/outliers.hpp): named, and left out of the
  // calibration and the effect search; `data` is the dataset without them, which every per-test
  // vector below follows.
  std::vector<calibration::OutlierTest> outliers;
  calibration::Dataset data;
  std::optional<OutliersKept> outliers_kept;  // present when there are outliers
  calibration::Uncertainty calibrated;        // the base law as `bondlab calibrate` fits `data`
  double peak_scatter = 0.0;  // relative replicate scatter of the strengths, the envelope segments' scale
  std::vector<std::string> degenerate;  // the base calibration's degenerate parameters, in words
  ModelFit base;
  std::vector<double> noise;         // per test [N]
  double noise_rms = 0.0;            // [N]
  std::vector<SelectionStep> steps;  // forward selection, step 0 ranks every candidate on the base
  ModelFit final_model;
  std::vector<std::string> missing_effects;
  std::vector<SegmentStats> unexplained;  // still flagged in the final model
  std::vector<std::string> patterns;      // across segments of the base fit, the envelope's first
  std::string verdict;
  double seconds = 0.0;
};

[[nodiscard]] Diagnosis diagnose(const calibration::Dataset& dataset, const DiagnoseOptions& options = {});

// The effects that compete in diagnose(): options.effects when named (std::invalid_argument for an
// unknown one), else every registered effect that can explain a rod curve — those acting in the
// rolling direction (bond_rolling, rolling_friction) only when the dataset holds rotation tests.
[[nodiscard]] std::vector<const contactlaw::Effect*> candidate_effects(const DiagnoseOptions& options,
                                                                       const calibration::Dataset& dataset);

}  // namespace bondlab::diagnosis
