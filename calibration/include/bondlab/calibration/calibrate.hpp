#pragma once
// The whole calibration of the base law, in the stages a user can follow:
//   1. per test (features.hpp): stiffness, peak, residual, noise;
//   2. across tests (envelope_fit.hpp): k_t, k_c, k_s, R_tb, R_cb, μ, and R_s0, m, n of Eq. 1;
//   3. the joint refinement of every free parameter against every sample (joint_fit.hpp);
//   4. uncertainty (uncertainty.hpp) and, optionally, the bootstrap (bootstrap.hpp).
// Parameters the data cannot identify (no tension test: R_tb; no crushing on the compression
// curves: R_cb; fewer than two positive normal forces among the shear tests: m and n; no residual
// plateau under F_n > 0: μ; ...) are held at `CalibrationOptions::defaults` and flagged with the
// reason. --fix and --free override that choice.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bondlab/calibration/bootstrap.hpp"
#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/envelope_fit.hpp"
#include "bondlab/calibration/features.hpp"
#include "bondlab/calibration/joint_fit.hpp"
#include "bondlab/calibration/law_model.hpp"
#include "bondlab/calibration/uncertainty.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

struct CalibrationOptions {
  std::map<std::string, double> fix;  // NAME -> value (SI): held at that value
  std::set<std::string> free;         // NAME: fitted even where the calibration would hold it
  // NAME -> (OTHER, factor): NAME = factor × OTHER, e.g. Eq. 2's R_s0 = 1.66 R_tb.
  std::map<std::string, std::pair<std::string, double>> tie;
  // Values for parameters the data do not identify: the paper's rod law (R_cb = 64 kN, ...).
  contactlaw::BondParameters defaults = contactlaw::paper_rod();
  JointFitOptions joint;
  int bootstrap = 0;  // resamples; 0: none
  std::uint64_t seed = 1;
};

struct StagedFit {
  std::vector<AnalysedTest> tests;                  // stage 1, in the dataset's order
  contactlaw::BondParameters parameters;            // stage 2 result (start of the joint refinement)
  std::vector<PeakPoint> shear_peaks;               // the points the envelope was fitted to
  std::optional<EnvelopeFit> envelope;              // R_s0, m, n (absent without shear peaks)
  std::map<std::string, ScalarEstimate> estimates;  // k_t, k_c, k_s, R_tb, R_cb, mu where estimated
  std::map<std::string, std::string> held;          // NAME -> why it is held (not identified or --fix)
};

[[nodiscard]] StagedFit staged_fit(const Dataset& dataset, const CalibrationOptions& options);
// The base-law model started at the staged values, with held and --fix parameters fixed.
[[nodiscard]] BaseLawModel make_base_model(const StagedFit& staged, const CalibrationOptions& options);

struct CalibrationResult {
  StagedFit staged;
  JointFitResult joint;
  Uncertainty uncertainty;
  std::optional<BootstrapResult> bootstrap;
  contactlaw::BondParameters parameters;  // the fitted law
  // Degenerate parameters, in words: one that ran to a bound, or m and n of Eq. 1 run off to absurd
  // values (m ≈ 1e11, n ≈ 0.006) where only their combination, the envelope at the tested normal
  // forces, is identified — which the sentence then gives. Such parameters get no interval.
  std::vector<std::string> degenerate;
  double seconds = 0.0;  // wall time of the calibration
};

// m above this makes (1 + m F_n/R_tb)^n ≈ (m F_n/R_tb)^n at every tested F_n: m and n then only act
// together, as a scale and a slope of the envelope.
inline constexpr double kDegenerateM = 1e3;
// n below this is an envelope flat to within a few per cent over the tested normal forces.
inline constexpr double kDegenerateN = 0.01;

// Throws std::invalid_argument for an unknown parameter name or a value outside its bounds.
[[nodiscard]] CalibrationResult calibrate(const Dataset& dataset, const CalibrationOptions& options = {});

// Peak shear strength of the fitted law at F_n and its standard error (delta method over the joint
// covariance of R_tb, R_s0, m, n, μ), for the envelope plot and its 95 % band.
struct EnvelopeValue {
  double peak = 0.0;
  double standard_error = 0.0;
};
[[nodiscard]] EnvelopeValue fitted_envelope(const JointFitResult& fit, double normal_force);

}  // namespace bondlab::calibration
