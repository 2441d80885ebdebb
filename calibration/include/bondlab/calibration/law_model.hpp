#pragma once
// What the joint fit and the uncertainty analysis fit: a model with a list of named parameters θ
// that predicts the force of a test at its measured displacements. The base law is one such model;
// the diagnosis fits the base law extended by "effects" (extra parameters whose zero value gives
// back the base law) through the same code by deriving its own model.

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {

struct ParameterSpec {
  std::string name;  // as in reports and on the command line (k_t, ..., mu, or an effect's names)
  std::string unit;  // SI unit, "" for dimensionless
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double initial = 0.0;  // start value (and the value if fixed)
  bool fixed = false;
  // A tied parameter is not fitted: its value is tie_factor × the value of `tied_to` (Eq. 2's
  // R_s0 = 1.66 R_tb). Empty: not tied.
  std::string tied_to;
  double tie_factor = 0.0;
  // Why the parameter is fixed when the calibration fixed it itself (e.g. "no compression test"),
  // empty otherwise. Shown in reports.
  std::string note;
};

class LawModel {
 public:
  virtual ~LawModel() = default;

  [[nodiscard]] const std::vector<ParameterSpec>& parameters() const noexcept { return specs_; }
  [[nodiscard]] std::size_t size() const noexcept { return specs_.size(); }
  // Index of the named parameter; throws std::invalid_argument naming the known ones.
  [[nodiscard]] std::size_t index(std::string_view name) const;
  [[nodiscard]] ParameterSpec& parameter(std::string_view name) { return specs_[index(name)]; }
  [[nodiscard]] const ParameterSpec& parameter(std::string_view name) const { return specs_[index(name)]; }
  void fix(std::string_view name, double value);
  void free(std::string_view name);
  // value(name) = factor × value(other) throughout the fit.
  void tie(std::string_view name, std::string_view other, double factor);
  [[nodiscard]] std::vector<double> initial_values() const;

  // Model forces at the test's measured displacements (test.curve.displacement). Must not throw for
  // θ within the bounds; may throw std::invalid_argument outside them (the fit then rejects the step).
  [[nodiscard]] virtual std::vector<double> simulate(std::span<const double> theta,
                                                     const MeasuredTest& test) const = 0;

  // Whether the model's prediction for this test depends on θ at all. A law without a rolling
  // direction predicts no moment whatever its parameters: the moment view of a rotation test then
  // carries no information on them, and the joint fit leaves it out of the solve and of the variance
  // factors (its residuals are still reported: the diagnosis weighs them).
  [[nodiscard]] virtual bool responds_to(const MeasuredTest& test) const { return !test.is_moment(); }

  // The model's strength for this test — the force at which the bond fails along the test's path —
  // or nullopt if the model does not fail on it. Brittle failure makes the curve residuals of the
  // samples after the peak jump when a strength changes, so they carry no gradient for it; the joint
  // fit therefore matches this against the measured peak as an extra "peak-feature" residual.
  // The default works for any model: it simulates the curve, takes the sample with the largest
  // force and bisects the displacement interval after it for the largest force reached before the
  // drop, so the result moves continuously with θ. Override with a closed form where there is one.
  [[nodiscard]] virtual std::optional<double> peak_force(std::span<const double> theta,
                                                         const MeasuredTest& test) const;

  // Model peak for a compression test: the crushing force, if the model crushes. The default
  // (like peak_force) looks for a drop in the simulated curve, which a law whose crushing leaves the
  // curve unchanged never shows.
  [[nodiscard]] virtual std::optional<double> crush_force(std::span<const double> theta,
                                                          const MeasuredTest& test) const;

 protected:
  LawModel() = default;
  explicit LawModel(std::vector<ParameterSpec> specs) : specs_(std::move(specs)) {}
  std::vector<ParameterSpec> specs_;
};

// Specs of the nine base parameters (kParameterNames order) with bounds: stiffnesses and strengths
// > 0, m >= 0, 0 < n <= 1, μ >= 0; initial values from `initial`.
[[nodiscard]] std::vector<ParameterSpec> base_parameter_specs(const contactlaw::BondParameters& initial);
// θ (first nine entries, kParameterNames order) <-> BondParameters.
[[nodiscard]] contactlaw::BondParameters to_bond_parameters(std::span<const double> theta);
[[nodiscard]] std::vector<double> to_theta(const contactlaw::BondParameters& p);

// The base law of paper Section 3.1 (contactlaw::BondLaw) through contactlaw::simulate_curve.
class BaseLawModel : public LawModel {
 public:
  explicit BaseLawModel(const contactlaw::BondParameters& initial = contactlaw::paper_rod());
  [[nodiscard]] std::vector<double> simulate(std::span<const double> theta,
                                             const MeasuredTest& test) const override;
  // Closed forms: R_tb (tension), R_sb(F_n) of Eq. 1 with the friction cap (shear), R_cb (compression).
  [[nodiscard]] std::optional<double> peak_force(std::span<const double> theta,
                                                 const MeasuredTest& test) const override;
  [[nodiscard]] std::optional<double> crush_force(std::span<const double> theta,
                                                  const MeasuredTest& test) const override;
};

}  // namespace bondlab::calibration
