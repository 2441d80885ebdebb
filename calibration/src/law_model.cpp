#include "bondlab/calibration/law_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bondlab/calibration/rotation_simulation.hpp"
#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/envelope.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

std::size_t LawModel::index(std::string_view name) const {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    if (specs_[i].name == name) return i;
  }
  std::string known;
  for (const auto& spec : specs_) known += (known.empty() ? "" : ", ") + spec.name;
  throw std::invalid_argument("unknown parameter '" + std::string(name) + "' (known: " + known + ")");
}

void LawModel::fix(std::string_view name, double value) {
  auto& spec = parameter(name);
  // An infinite value is accepted where the bound is infinite (R_cb = inf: the bond never crushes).
  if (!(value >= spec.lower && value <= spec.upper)) {
    throw std::invalid_argument("value " + std::to_string(value) + " for " + spec.name + " lies outside [" +
                                std::to_string(spec.lower) + ", " + std::to_string(spec.upper) + "]");
  }
  spec.initial = value;
  spec.fixed = true;
}

void LawModel::free(std::string_view name) {
  auto& spec = parameter(name);
  spec.fixed = false;
  spec.tied_to.clear();
  spec.note.clear();
}

void LawModel::tie(std::string_view name, std::string_view other, double factor) {
  const std::size_t o = index(other);
  auto& spec = parameter(name);
  if (spec.name == specs_[o].name) throw std::invalid_argument("a parameter cannot be tied to itself");
  if (!specs_[o].tied_to.empty())
    throw std::invalid_argument("cannot tie to '" + specs_[o].name + "', which is tied itself");
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("tie factor must be positive and finite");
  spec.tied_to = specs_[o].name;
  spec.tie_factor = factor;
  spec.fixed = false;
  spec.initial = factor * specs_[o].initial;
}

std::vector<double> LawModel::initial_values() const {
  std::vector<double> theta;
  theta.reserve(specs_.size());
  for (const auto& spec : specs_) theta.push_back(spec.initial);
  return theta;
}

namespace {

// The same for a rotation test: its path (slip and rotation) is cut after sample i + 1 and that
// sample moved between i and i + 1 at one fraction for both.
std::optional<double> rotation_peak(const LawModel& model, std::span<const double> theta,
                                    const MeasuredTest& test, const std::vector<double>& values,
                                    std::size_t i) {
  MeasuredTest probe = test;
  const auto keep = static_cast<std::ptrdiff_t>(i + 2);
  for (auto* v : {&probe.curve.displacement, &probe.curve.force, &probe.rotation.slip,
                  &probe.rotation.rotation, &probe.rotation.shear_force, &probe.rotation.moment}) {
    if (static_cast<std::ptrdiff_t>(v->size()) > keep) v->erase(v->begin() + keep, v->end());
  }
  probe.lines.clear();
  auto lerp = [&](const std::vector<double>& v, double t) { return v[i] + t * (v[i + 1] - v[i]); };
  double lo = 0.0, hi = 1.0, best = values[i];
  const double drop_threshold = values[i] - 0.5 * (values[i] - values[i + 1]);
  for (int k = 0; k < 40 && hi - lo > 1e-14; ++k) {
    const double mid = 0.5 * (lo + hi);
    probe.curve.displacement.back() = lerp(test.curve.displacement, mid);
    probe.rotation.slip.back() = lerp(test.rotation.slip, mid);
    probe.rotation.rotation.back() = lerp(test.rotation.rotation, mid);
    const double f = model.simulate(theta, probe).back();
    if (f > drop_threshold) {
      lo = mid;
      best = std::max(best, f);
    } else {
      hi = mid;
    }
  }
  return best;
}

// Largest force on the simulated curve before its first significant drop, refined between samples.
std::optional<double> simulated_peak(const LawModel& model, std::span<const double> theta,
                                     const MeasuredTest& test) {
  const auto forces = model.simulate(theta, test);
  if (forces.size() < 2) return std::nullopt;
  const auto i = static_cast<std::size_t>(std::max_element(forces.begin(), forces.end()) - forces.begin());
  if (i + 1 >= forces.size()) return std::nullopt;  // still rising at the end: no failure on this path
  // The model failed between sample i and i+1 (or softened after i). Bisect on a copy of the test
  // whose last displacement is the probe: the largest force reached while the bond still holds.
  if (test.is_rotation_test()) return rotation_peak(model, theta, test, forces, i);
  MeasuredTest probe;
  probe.curve.type = test.curve.type;
  probe.curve.normal_force = test.curve.normal_force;
  probe.curve.displacement.assign(test.curve.displacement.begin(),
                                  test.curve.displacement.begin() + static_cast<std::ptrdiff_t>(i + 2));
  double lo = test.curve.displacement[i];
  double hi = test.curve.displacement[i + 1];
  double best = forces[i];
  const double drop_threshold = forces[i] - 0.5 * (forces[i] - forces[i + 1]);
  for (int k = 0; k < 40 && hi - lo > 1e-14 * std::max(hi, 1e-30); ++k) {
    const double mid = 0.5 * (lo + hi);
    probe.curve.displacement.back() = mid;
    const double f = model.simulate(theta, probe).back();
    if (f > drop_threshold) {
      lo = mid;
      best = std::max(best, f);
    } else {
      hi = mid;
    }
  }
  return best;
}

}  // namespace

std::optional<double> LawModel::peak_force(std::span<const double> theta, const MeasuredTest& test) const {
  return simulated_peak(*this, theta, test);
}

std::optional<double> LawModel::crush_force(std::span<const double> theta, const MeasuredTest& test) const {
  return simulated_peak(*this, theta, test);
}

std::vector<ParameterSpec> base_parameter_specs(const cl::BondParameters& initial) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<ParameterSpec> specs;
  for (const auto name : cl::kParameterNames) {
    ParameterSpec spec;
    spec.name = std::string(name);
    spec.unit = std::string(cl::parameter_unit(name));
    spec.initial = cl::get_parameter(initial, name);
    // Stiffnesses, strengths and n must be strictly positive for a usable law (R_tb = 0 would mean
    // "no bond", R_s0 = 0 no shear strength, n = 0 a flat envelope); a tiny positive floor keeps the
    // fit inside. m and μ may be zero.
    const bool strictly_positive = name != "m" && name != "mu";
    spec.lower = strictly_positive ? (name == "n" ? 1e-6 : std::max(1e-9 * spec.initial, 1e-12)) : 0.0;
    if (!std::isfinite(spec.lower)) spec.lower = 1e-12;
    spec.upper = inf;
    if (name == "n") spec.upper = 1.0;
    specs.push_back(std::move(spec));
  }
  return specs;
}

cl::BondParameters to_bond_parameters(std::span<const double> theta) {
  if (theta.size() < cl::kParameterNames.size())
    throw std::invalid_argument("theta has fewer than 9 entries");
  cl::BondParameters p;
  for (std::size_t i = 0; i < cl::kParameterNames.size(); ++i)
    cl::set_parameter(p, cl::kParameterNames[i], theta[i]);
  return p;
}

std::vector<double> to_theta(const cl::BondParameters& p) {
  std::vector<double> theta;
  for (const auto name : cl::kParameterNames) theta.push_back(cl::get_parameter(p, name));
  return theta;
}

BaseLawModel::BaseLawModel(const cl::BondParameters& initial) : LawModel(base_parameter_specs(initial)) {}

std::vector<double> BaseLawModel::simulate(std::span<const double> theta, const MeasuredTest& test) const {
  const cl::BondLaw law(to_bond_parameters(theta));
  if (test.is_rotation_test()) return simulate_rotation_view(law, test);
  return cl::simulate_curve(law, test.type(), test.normal_force(), test.curve.displacement);
}

std::optional<double> BaseLawModel::peak_force(std::span<const double> theta,
                                               const MeasuredTest& test) const {
  const auto p = to_bond_parameters(theta);
  switch (test.type()) {
    case cl::TestType::tension: return p.R_tb;
    case cl::TestType::compression: return crush_force(theta, test);
    case cl::TestType::shear: return cl::peak_shear_strength(p, test.normal_force());
    // The base law has no moment: a shear_torsion test's shear force fails at R_sb as in shear.
    case cl::TestType::torsion:
    case cl::TestType::shear_torsion: return RotationSimulation(cl::BondLaw(p), test).peak();
  }
  return std::nullopt;
}

std::optional<double> BaseLawModel::crush_force(std::span<const double> theta, const MeasuredTest&) const {
  const auto p = to_bond_parameters(theta);
  if (!std::isfinite(p.R_cb)) return std::nullopt;
  return p.R_cb;
}

}  // namespace bondlab::calibration
