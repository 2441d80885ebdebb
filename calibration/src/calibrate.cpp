#include "bondlab/calibration/calibrate.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bondlab/common/distributions.hpp"
#include "bondlab/contactlaw/envelope.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

void check_name(std::string_view name) {
  if (std::find(cl::kParameterNames.begin(), cl::kParameterNames.end(), name) == cl::kParameterNames.end()) {
    std::string known;
    for (const auto n : cl::kParameterNames) known += (known.empty() ? "" : ", ") + std::string(n);
    throw std::invalid_argument("unknown parameter '" + std::string(name) + "' (known: " + known + ")");
  }
}

std::string kilonewtons(double force) {
  std::ostringstream out;
  out.precision(4);
  out << force / 1e3 << " kN";
  return out.str();
}

// See CalibrationResult::degenerate. Marks the parameters concerned as not identified.
std::vector<std::string> find_degenerate(const StagedFit& staged, const JointFitResult& fit,
                                         Uncertainty& uncertainty) {
  std::vector<std::string> notes;
  auto estimate = [&](std::string_view name) -> ParameterEstimate* {
    for (auto& p : uncertainty.parameters) {
      if (p.name == name) return &p;
    }
    return nullptr;
  };
  for (std::size_t j = 0; j < fit.size(); ++j) {
    if (fit.at_bound[j] && !fit.parameters[j].fixed)
      notes.push_back(fit.parameters[j].name + " = " + number(fit.values[j]) +
                      " ran to a bound of its range");
  }
  const std::size_t m = fit.index("m");
  const std::size_t n = fit.index("n");
  const bool envelope_free = !fit.parameters[m].fixed || !fit.parameters[n].fixed;
  if (envelope_free && (fit.values[m] > kDegenerateM || fit.values[n] < kDegenerateN)) {
    std::set<double> levels;
    for (const auto& p : staged.shear_peaks) {
      if (p.normal_force > 0.0) levels.insert(p.normal_force);
    }
    std::string text = "m = " + number(fit.values[m]) + " and n = " + number(fit.values[n]) +
                       " are not identified separately (Eq. 1 has degenerated into a flat power law)";
    if (!levels.empty()) {
      text += "; what the data fix is the envelope:";
      const std::vector<double> ends{*levels.begin(), *levels.rbegin()};
      for (std::size_t k = 0; k < ends.size(); ++k) {
        if (k == 1 && ends[1] == ends[0]) break;
        const auto e = fitted_envelope(fit, ends[k]);
        text += std::string(k ? "," : "") + " R_sb(" + kilonewtons(ends[k]) + ") = " + kilonewtons(e.peak) +
                " ± " + number(e.standard_error) + " N";
      }
    }
    notes.push_back(text);
    for (const auto* name : {"m", "n"}) {
      if (auto* p = estimate(name); p != nullptr && !p->fixed) {
        p->identified = false;
        p->standard_error.reset();
        p->ci95_low.reset();
        p->ci95_high.reset();
        constexpr const char* kWhy =
            "degenerate: only the envelope at the tested normal forces is identified";
        p->note = p->note.empty() ? kWhy : p->note + "; " + kWhy;
      }
    }
  }
  return notes;
}

// A stiffness is a property of each specimen: its spread between specimens is read directly from
// the per-test slopes (stage 1). The joint fit's standard error, which sees that spread only through
// the curves' residuals, can come out far below it (0.04 % for k_c from two compression tests whose
// slopes differ by 1.5 %), and its interval then misses. The standard error of a stiffness is
// therefore at least sd(per-test slopes)/sqrt(N), with a t quantile of N − 1 degrees of freedom, and
// its interval at least as wide as that one.
void floor_stiffness_errors(const Dataset& dataset, const StagedFit& staged, Uncertainty& uncertainty) {
  const std::pair<const char*, cl::TestType> stiffnesses[] = {
      {"k_t", cl::TestType::tension}, {"k_c", cl::TestType::compression}, {"k_s", cl::TestType::shear}};
  std::array<std::vector<double>, 3> slopes;
  for (std::size_t k = 0; k < slopes.size(); ++k) {
    for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
      if (dataset.tests[t].type() == stiffnesses[k].second && staged.tests[t].features.stiffness > 0.0)
        slopes[k].push_back(staged.tests[t].features.stiffness);
    }
  }
  // The specimens' relative stiffness scatter, pooled over the three test types (the same rods, the
  // same cement): each slope's relative deviation from its type's mean. Two compression slopes alone
  // say little about their scatter — they may agree to 0.01 % by chance while their mean is 0.2 %
  // off — and the pooled figure, with its own degrees of freedom, is what keeps that interval honest.
  double pooled_squares = 0.0;
  std::size_t pooled_dof = 0;
  for (const auto& type_slopes : slopes) {
    if (type_slopes.size() < 2) continue;
    const double mean = mean_estimate(type_slopes)->value;
    for (const double k : type_slopes) pooled_squares += ((k - mean) / mean) * ((k - mean) / mean);
    pooled_dof += type_slopes.size() - 1;
  }
  const double pooled_scatter =
      pooled_dof > 0 ? std::sqrt(pooled_squares / static_cast<double>(pooled_dof)) : 0.0;
  for (std::size_t k = 0; k < slopes.size(); ++k) {
    const auto& type_slopes = slopes[k];
    if (type_slopes.size() < 2) continue;
    const auto spread = mean_estimate(type_slopes);
    const double n = static_cast<double>(type_slopes.size());
    // The candidate intervals' half-widths: the type's own spread, and the pooled scatter.
    const double own_half = distributions::student_t_quantile(0.975, n - 1.0) * spread->stderr_;
    const double pooled_stderr = pooled_scatter * spread->value / std::sqrt(n);
    const double pooled_half =
        distributions::student_t_quantile(0.975, static_cast<double>(pooled_dof)) * pooled_stderr;
    for (auto& p : uncertainty.parameters) {
      if (p.name != stiffnesses[k].first || !p.standard_error || !p.ci95_low || !p.ci95_high) continue;
      // The wider interval wins, not the larger standard error: a spread read from two slopes is
      // itself uncertain, which its t quantile (12.7 for one degree of freedom) carries.
      const double joint_half = 0.5 * (*p.ci95_high - *p.ci95_low);
      if (!(std::max(own_half, pooled_half) > joint_half)) continue;
      const bool own = own_half >= pooled_half;
      p.standard_error = own ? spread->stderr_ : pooled_stderr;
      p.degrees_of_freedom = own ? type_slopes.size() - 1 : pooled_dof;
      const double half = std::max(own_half, pooled_half);
      p.ci95_low = std::max(p.value - half, 0.0);
      p.ci95_high = p.value + half;
      p.note =
          own ? "stderr from the spread of the " + std::to_string(type_slopes.size()) + " per-test slopes"
              : "stderr from the specimens' stiffness scatter, pooled over the " +
                    std::to_string(pooled_dof + 3) + " per-test slopes of every test type";
    }
  }
}

// m and n of Eq. 1 lie on a curved ridge (both bend the same envelope): the linearised interval
// value ± t·stderr is too short on one side of it. Each is widened to cover the profile-likelihood
// interval on the shear peaks (envelope_profile_interval), which follows the ridge; the peaks, one per
// specimen, are what identify the two.
void widen_to_envelope_profile(const StagedFit& staged, const JointFitResult& fit, Uncertainty& uncertainty) {
  constexpr double kLimitM = 1e3;  // a profile still open there is reported there
  const std::array<double, 3> estimate{fit.value("R_s0"), fit.value("m"), fit.value("n")};
  for (const auto& [name, which] : {std::pair<const char*, std::size_t>{"m", 1}, {"n", 2}}) {
    for (auto& p : uncertainty.parameters) {
      if (p.name != name || !p.ci95_low || !p.ci95_high || p.fixed) continue;
      const auto profile = envelope_profile_interval(staged.shear_peaks, fit.value("R_tb"), fit.value("mu"),
                                                     estimate, which, kLimitM);
      if (!profile || !(profile->low < *p.ci95_low || profile->high > *p.ci95_high)) continue;
      p.ci95_low = std::min(*p.ci95_low, profile->low);
      p.ci95_high = std::max(*p.ci95_high, profile->high);
      constexpr const char* kWhy = "95 % interval widened to the profile likelihood on the shear peaks";
      p.note = p.note.empty() ? kWhy : p.note + "; " + kWhy;
    }
  }
}

void check_options(const CalibrationOptions& options) {
  {
    // --fix values must make a usable law: the same bounds as the fit's (BaseLawModel::fix checks).
    BaseLawModel bounds(options.defaults);
    for (const auto& [name, value] : options.fix) {
      check_name(name);
      if (name == "R_cb" && std::isinf(value) && value > 0) continue;  // inf: never crushes
      bounds.fix(name, value);
    }
  }
  for (const auto& [name, tie] : options.tie) {
    check_name(name);
    check_name(tie.first);
    if (options.fix.contains(name) || options.free.contains(name) || options.tie.contains(tie.first)) {
      throw std::invalid_argument("parameter '" + name + "' cannot be tied and also fixed, free or tied-to");
    }
    if (!(tie.second > 0.0) || !std::isfinite(tie.second))
      throw std::invalid_argument("tie factor must be positive");
  }
  for (const auto& name : options.free) {
    check_name(name);
    if (options.fix.contains(name))
      throw std::invalid_argument("parameter '" + name + "' is both fixed and free");
  }
}

// What stage 1 reads from the tests' features, per test type.
struct StageFeatures {
  std::vector<double> k_t, k_c, k_s, tension_peaks, crush_forces;
  std::vector<std::array<double, 2>> plateaus;  // (normal force, residual force) of shear tests
  double largest_compression = 0.0;
  std::set<double> positive_levels;  // normal forces > 0 of the shear peaks
};

// The features of every test, sorted by what they estimate; the shear peaks go to staged.shear_peaks.
StageFeatures gather_features(const Dataset& dataset, StagedFit& staged) {
  StageFeatures s;
  for (std::size_t t = 0; t < dataset.tests.size(); ++t) {
    const auto& test = dataset.tests[t];
    const auto& f = staged.tests[t].features;
    switch (test.type()) {
      case cl::TestType::tension:
        if (f.stiffness > 0.0) s.k_t.push_back(f.stiffness);
        if (f.has_peak) s.tension_peaks.push_back(f.peak_force);
        break;
      case cl::TestType::compression:
        if (f.stiffness > 0.0) s.k_c.push_back(f.stiffness);
        if (f.has_peak) s.crush_forces.push_back(f.peak_force);
        s.largest_compression = std::max(s.largest_compression,
                                         *std::max_element(test.curve.force.begin(), test.curve.force.end()));
        break;
      case cl::TestType::shear:
        if (f.stiffness > 0.0) s.k_s.push_back(f.stiffness);
        if (f.has_peak) {
          staged.shear_peaks.push_back({test.normal_force(), f.peak_force, f.peak_stderr});
          if (test.normal_force() > 0.0) s.positive_levels.insert(test.normal_force());
        }
        if (f.has_residual && test.normal_force() > 0.0)
          s.plateaus.push_back({test.normal_force(), f.residual_force});
        break;
      // Rotation tests inform the rolling direction (bond_rolling: rotation_fit.hpp), not the base
      // law's staged estimates: a shear_torsion test fails on the ellipse, below R_sb.
      case cl::TestType::torsion:
      case cl::TestType::shear_torsion: break;
    }
  }
  return s;
}

// Stage 1's estimates, written into staged.parameters; a parameter without one is held (unless
// --free) with the reason.
struct Stage {
  StagedFit& staged;
  const CalibrationOptions& options;

  void hold(const std::string& name, const std::string& why) {
    if (!options.free.contains(name))
      staged.held[name] = why + "; held at " + number(cl::get_parameter(staged.parameters, name));
  }

  void estimate_stiffness(const std::string& name, const std::vector<double>& values, const char* test) {
    if (values.empty()) {
      hold(name, std::string("not identified: no ") + test + " test with a rising elastic branch");
      return;
    }
    auto e = *mean_estimate(values);
    e.value = median(values);  // robust to one odd specimen
    staged.estimates[name] = e;
    cl::set_parameter(staged.parameters, name, e.value);
  }

  // R_tb from the tension peaks, R_cb from the crushing forces, μ from the shear plateaus.
  void estimate_strengths(const StageFeatures& s) {
    auto& p = staged.parameters;
    if (const auto e = mean_estimate(s.tension_peaks)) {
      staged.estimates["R_tb"] = *e;
      p.R_tb = e->value;
    } else {
      hold("R_tb", "not identified: no tension test with a visible failure");
    }
    if (const auto e = mean_estimate(s.crush_forces)) {
      staged.estimates["R_cb"] = *e;
      p.R_cb = e->value;
    } else {
      hold("R_cb", s.crush_forces.empty() && s.largest_compression > 0.0
                       ? "not identified: no crushing visible on the compression curves (forces up to " +
                             number(s.largest_compression) + " N)"
                       : "not identified: no compression test");
    }
    if (const auto e = fit_friction(s.plateaus)) {
      staged.estimates["mu"] = *e;
      p.mu = e->value;
    } else {
      hold("mu", "not identified: no residual plateau in a shear test with F_n > 0");
    }
  }

  // --fix values take effect before Eq. 1 is fitted, so that e.g. m = 1 shapes R_s0 and n.
  void apply_fixes_and_ties() {
    auto& p = staged.parameters;
    for (const auto& [name, value] : options.fix) {
      cl::set_parameter(p, name, value);
      staged.held[name] = "fixed by --fix";
    }
    for (const auto& [name, tie] : options.tie) {
      cl::set_parameter(p, name, tie.second * cl::get_parameter(p, tie.first));
      staged.held[name] = "tied: " + name + " = " + number(tie.second) + " " + tie.first;
    }
  }

  // R_s0, m and n of Eq. 1 from the shear peaks (those held keep their values).
  void fit_shear_envelope(const std::set<double>& positive_levels) {
    auto& p = staged.parameters;
    if (staged.shear_peaks.empty()) {
      for (const auto* name : {"R_s0", "m", "n"}) {
        if (!staged.held.contains(name)) hold(name, "not identified: no shear test with a visible peak");
      }
      return;
    }
    if (positive_levels.size() < 2) {
      // One positive level fixes one point of the power law: m and n cannot both be read from it.
      for (const auto* name : {"m", "n"}) {
        if (!staged.held.contains(name))
          hold(name, "not identified: shear peaks at fewer than two normal forces > 0");
      }
    }
    EnvelopeFitOptions envelope;
    envelope.R_tb = p.R_tb;
    envelope.mu = p.mu;
    envelope.initial = {staged.held.contains("R_s0") ? p.R_s0 : 0.0, p.m,
                        staged.held.contains("n") ? p.n : 0.3};
    envelope.fixed = {staged.held.contains("R_s0"), staged.held.contains("m"), staged.held.contains("n")};
    auto fit = fit_envelope(staged.shear_peaks, envelope);
    staged.envelope = fit;
    if (fit.converged) {
      if (!envelope.fixed[0]) p.R_s0 = fit.values[0];
      if (!envelope.fixed[1]) p.m = fit.values[1];
      if (!envelope.fixed[2]) p.n = fit.values[2];
    }
  }
};

}  // namespace

StagedFit staged_fit(const Dataset& dataset, const CalibrationOptions& options) {
  check_options(options);
  StagedFit staged;
  staged.tests = analyse_dataset(dataset);
  staged.parameters = options.defaults;
  const StageFeatures features = gather_features(dataset, staged);
  Stage stage{staged, options};
  stage.estimate_stiffness("k_t", features.k_t, "tension");
  stage.estimate_stiffness("k_c", features.k_c, "compression");
  stage.estimate_stiffness("k_s", features.k_s, "shear");
  stage.estimate_strengths(features);
  stage.apply_fixes_and_ties();
  stage.fit_shear_envelope(features.positive_levels);
  // Held parameters keep their default or --fix value.
  return staged;
}

BaseLawModel make_base_model(const StagedFit& staged, const CalibrationOptions& options) {
  BaseLawModel model(staged.parameters);
  for (const auto& [name, why] : staged.held) {
    if (options.tie.contains(name)) continue;
    model.fix(name, cl::get_parameter(staged.parameters, name));
    model.parameter(name).note = why;
  }
  for (const auto& [name, tie] : options.tie) {
    model.tie(name, tie.first, tie.second);
    model.parameter(name).note = staged.held.at(name);
  }
  for (const auto& name : options.free) model.free(name);
  // An infinite value cannot be fitted (R_cb = inf: never crushes): it stays fixed.
  for (const auto name : cl::kParameterNames) {
    auto& spec = model.parameter(name);
    if (!std::isfinite(spec.initial) && !spec.fixed) {
      spec.fixed = true;
      spec.note = "infinite: held";
    }
  }
  return model;
}

CalibrationResult calibrate(const Dataset& dataset, const CalibrationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  CalibrationResult result;
  result.staged = staged_fit(dataset, options);
  const auto model = make_base_model(result.staged, options);
  result.joint = fit_joint(model, dataset, result.staged.tests, options.joint);
  result.uncertainty = summarise_uncertainty(result.joint);
  result.parameters = to_bond_parameters(result.joint.values);
  floor_stiffness_errors(dataset, result.staged, result.uncertainty);
  widen_to_envelope_profile(result.staged, result.joint, result.uncertainty);
  result.degenerate = find_degenerate(result.staged, result.joint, result.uncertainty);
  if (options.bootstrap > 0) {
    BaseLawModel start_model = model;
    for (std::size_t j = 0; j < start_model.size(); ++j) {
      start_model.parameter(model.parameters()[j].name).initial = result.joint.values[j];
    }
    auto replicate = options.joint;
    replicate.weights = result.joint.weights;
    result.bootstrap = bootstrap_tests(start_model, dataset, result.staged.tests, options.bootstrap,
                                       options.seed, replicate);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

EnvelopeValue fitted_envelope(const JointFitResult& fit, double normal_force) {
  const auto theta = fit.values;
  auto peak = [&](const std::vector<double>& t) {
    return cl::peak_shear_strength(to_bond_parameters(t), normal_force);
  };
  EnvelopeValue out;
  out.peak = peak(theta);
  std::vector<double> gradient(theta.size(), 0.0);
  for (const auto* name : {"R_tb", "R_s0", "m", "n", "mu"}) {
    const std::size_t j = fit.index(name);
    if (!fit.standard_error(j)) continue;
    const double h = 1e-6 * std::max(std::fabs(theta[j]), 1e-6);
    auto plus = theta, minus = theta;
    plus[j] += h;
    minus[j] = std::max(minus[j] - h, fit.parameters[j].lower);
    if (fit.parameters[j].upper < plus[j]) plus[j] = fit.parameters[j].upper;
    gradient[j] = (peak(plus) - peak(minus)) / (plus[j] - minus[j]);
  }
  double variance = 0.0;
  for (std::size_t a = 0; a < theta.size(); ++a) {
    for (std::size_t b = 0; b < theta.size(); ++b) variance += gradient[a] * fit.cov(a, b) * gradient[b];
  }
  out.standard_error = std::sqrt(std::max(variance, 0.0));
  return out;
}

}  // namespace bondlab::calibration
