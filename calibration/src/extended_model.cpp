#include "bondlab/calibration/extended_model.hpp"

#include <cmath>
#include <stdexcept>

#include "bondlab/calibration/rotation_simulation.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

ExtendedLawModel::ExtendedLawModel(std::vector<ParameterSpec> base, std::vector<const cl::Effect*> effects,
                                   const std::vector<std::vector<double>>& starts)
    : LawModel(std::move(base)), effects_(std::move(effects)) {
  if (specs_.size() != cl::kParameterNames.size()) {
    throw std::invalid_argument("the extended model needs the nine base parameters first");
  }
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    rotates_ = rotates_ || effects_[e]->uses_rotation();
    offsets_.push_back(specs_.size());
    const auto parameters = effects_[e]->parameters();
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      ParameterSpec spec;
      spec.name = std::string(effects_[e]->name()) + "." + parameters[i].name;
      spec.unit = parameters[i].unit;
      spec.lower = parameters[i].lower;
      spec.upper = parameters[i].upper;
      spec.initial = e < starts.size() && i < starts[e].size() ? starts[e][i] : parameters[i].typical;
      specs_.push_back(std::move(spec));
    }
  }
}

std::vector<cl::ActiveEffect> ExtendedLawModel::active_effects(std::span<const double> theta) const {
  std::vector<cl::ActiveEffect> active;
  active.reserve(effects_.size());
  for (std::size_t e = 0; e < effects_.size(); ++e) {
    const std::size_t count = effects_[e]->parameters().size();
    active.push_back(
        {effects_[e], std::vector<double>(theta.begin() + static_cast<std::ptrdiff_t>(offsets_[e]),
                                          theta.begin() + static_cast<std::ptrdiff_t>(offsets_[e] + count))});
  }
  return active;
}

cl::ExtendedLaw ExtendedLawModel::law(std::span<const double> theta) const {
  return cl::ExtendedLaw(to_bond_parameters(theta.first(cl::kParameterNames.size())), active_effects(theta));
}

std::vector<double> ExtendedLawModel::simulate(std::span<const double> theta,
                                               const MeasuredTest& test) const {
  const auto extended = law(theta);
  if (test.is_rotation_test()) return simulate_rotation_view(extended, test);
  return cl::simulate_curve(extended, test.type(), test.normal_force(), test.curve.displacement);
}

bool ExtendedLawModel::responds_to(const MeasuredTest& test) const { return rotates_ || !test.is_moment(); }

std::optional<double> ExtendedLawModel::peak_force(std::span<const double> theta,
                                                   const MeasuredTest& test) const {
  const auto extended = law(theta);
  switch (test.type()) {
    case cl::TestType::tension: return extended.parameters().R_tb;
    case cl::TestType::compression: return crush_force(theta, test);
    case cl::TestType::shear: return extended.peak_strength(test.normal_force());
    // Rotation tests fail on the ellipse of shear force and moment: where along the measured path
    // is what the simulation finds.
    case cl::TestType::torsion:
    case cl::TestType::shear_torsion: return RotationSimulation(extended, test).peak();
  }
  return std::nullopt;
}

std::optional<double> ExtendedLawModel::crush_force(std::span<const double> theta,
                                                    const MeasuredTest&) const {
  const double R_cb = theta[4];  // kParameterNames: k_t k_c k_s R_tb R_cb ...
  if (!std::isfinite(R_cb)) return std::nullopt;
  return R_cb;
}

}  // namespace bondlab::calibration
