#pragma once
// The base law extended by effects, as a model the calibration's joint fit can fit: θ holds the
// nine base parameters (kParameterNames order) followed by every effect's parameters, named
// "EFFECT.PARAM". With every effect parameter at its zero value the model is the base law.

#include <vector>

#include "bondlab/calibration/law_model.hpp"
#include "bondlab/contactlaw/extended_law.hpp"

namespace bondlab::calibration {

class ExtendedLawModel : public LawModel {
 public:
  // `base` carries the base parameters' bounds, start values and fixed flags (e.g. from a fit);
  // each effect's parameters start at `starts[i]` (its typical values when `starts` is empty).
  ExtendedLawModel(std::vector<ParameterSpec> base, std::vector<const contactlaw::Effect*> effects,
                   const std::vector<std::vector<double>>& starts = {});

  [[nodiscard]] const std::vector<const contactlaw::Effect*>& effects() const noexcept { return effects_; }
  [[nodiscard]] contactlaw::ExtendedLaw law(std::span<const double> theta) const;
  [[nodiscard]] std::vector<contactlaw::ActiveEffect> active_effects(std::span<const double> theta) const;

  [[nodiscard]] std::vector<double> simulate(std::span<const double> theta,
                                             const MeasuredTest& test) const override;
  // Moment views too, when an effect acts in the rolling direction (bond_rolling, rolling_friction).
  [[nodiscard]] bool responds_to(const MeasuredTest& test) const override;
  // The strengths the extended law breaks at: R_tb, R_sb(F_n) after the effects' strength hooks, R_cb.
  [[nodiscard]] std::optional<double> peak_force(std::span<const double> theta,
                                                 const MeasuredTest& test) const override;
  [[nodiscard]] std::optional<double> crush_force(std::span<const double> theta,
                                                  const MeasuredTest& test) const override;

 private:
  std::vector<const contactlaw::Effect*> effects_;
  std::vector<std::size_t> offsets_;  // index in θ of each effect's first parameter
  bool rotates_ = false;              // an effect acts in the rolling direction
};

}  // namespace bondlab::calibration
