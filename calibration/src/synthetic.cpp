#include "bondlab/calibration/synthetic.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "bondlab/calibration/random.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {

namespace cl = bondlab::contactlaw;

namespace {

std::string condition_id(const cl::RodTestSpec& spec, int replicate) {
  const char letter = static_cast<char>('a' + replicate);
  if (spec.type == cl::TestType::tension) return std::string("T-") + letter;
  if (spec.type == cl::TestType::compression) return std::string("C-") + letter;
  return fmt::format("S{:g}kN-{}", spec.normal_force / 1e3, letter);
}

cl::BondParameters specimen_law(const SyntheticOptions& o, const cl::RodTestSpec& spec, SplitMix64& rng) {
  cl::BondParameters p = o.law;
  if (!o.noise_free) {
    p.k_t *= 1.0 + o.stiffness_scatter * rng.normal();
    p.k_c *= 1.0 + o.stiffness_scatter * rng.normal();
    p.k_s *= 1.0 + o.stiffness_scatter * rng.normal();
    p.R_tb *= 1.0 + o.strength_scatter * rng.normal();
    if (std::isfinite(p.R_cb)) p.R_cb *= 1.0 + o.strength_scatter * rng.normal();
    p.R_s0 *= 1.0 + o.strength_scatter * rng.normal();
  }
  if (o.envelope && spec.type == cl::TestType::shear && spec.normal_force > 0.0) {
    // Eq. 1's peak is proportional to R_s0 (below the friction cap): rescaling R_s0 moves this
    // specimen's peak onto the parabola, its own scatter draw included.
    const double nominal = cl::peak_shear_strength(o.law, spec.normal_force);
    const double target = o.envelope->peak(o.law.R_s0, spec.normal_force);
    p.R_s0 *= target / nominal;
  }
  if (o.defect && o.defect->test_id == spec.test_id) {
    p.R_tb *= o.defect->strength_factor;
    if (std::isfinite(p.R_cb)) p.R_cb *= o.defect->strength_factor;
    p.R_s0 *= o.defect->strength_factor;
  }
  return p;
}

void add_noise(MeasuredTest& test, const SyntheticOptions& o, double force_scale, SplitMix64& rng) {
  if (o.noise_free) return;
  const double sigma = o.noise_absolute + o.noise_relative * force_scale;
  for (double& f : test.curve.force) f += sigma * rng.normal();
}

double nominal_scale(const cl::BondParameters& p, const cl::RodTestSpec& spec) {
  const auto run = cl::run_rod_test(cl::BondLaw(p), spec);
  double scale = 0.0;
  for (const double f : run.curve.force) scale = std::max(scale, std::fabs(f));
  return scale;
}

MeasuredTest to_measured(cl::RodCurve curve, const std::string& specimen) {
  MeasuredTest test;
  test.curve = std::move(curve);
  test.specimen = specimen;
  test.metadata["specimen"] = specimen;
  test.lines.assign(test.curve.force.size(), 0);
  return test;
}

// Paper-like curve shapes (b), sampled on the suite's grid with the failure point inserted.
cl::RodCurve paper_like_curve(const cl::BondParameters& p, const cl::RodTestSpec& spec) {
  cl::RodCurve curve;
  curve.test_id = spec.test_id;
  curve.type = spec.type;
  curve.normal_force = spec.normal_force;
  constexpr double kCurvature = 0.06;  // the secant stiffness at the peak is 6 % below the initial one
  std::vector<double> grid;
  const auto steps = static_cast<std::size_t>(std::ceil(spec.max_displacement / spec.increment - 1e-9));
  for (std::size_t i = 0; i <= steps; ++i)
    grid.push_back(std::min(static_cast<double>(i) * spec.increment, spec.max_displacement));
  auto insert = [&](double u) {
    const auto at = std::lower_bound(grid.begin(), grid.end(), u);
    if (at == grid.end() || *at != u) grid.insert(at, u);
  };
  std::function<double(double)> force;
  if (spec.type == cl::TestType::tension) {
    // F = k u (1 - c u/u_f) up to R_tb, then 0.
    const double u_f = p.R_tb / (p.k_t * (1.0 - kCurvature));
    insert(u_f);
    force = [=](double u) { return u <= u_f ? p.k_t * u * (1.0 - kCurvature * u / u_f) : 0.0; };
  } else if (spec.type == cl::TestType::compression) {
    // Linear (slightly softening) to R_cb, then the stiffness drops to 20 % while the cement crushes
    // over 0.35 R_cb/k_c, then re-stiffens to 1.1 k_c as the contact area between the rods grows.
    const double u_c = p.R_cb / (p.k_c * (1.0 - kCurvature));
    const double crush_length = 0.35 * p.R_cb / p.k_c;
    const double transition = 0.15 * p.R_cb / p.k_c;
    insert(u_c);
    force = [=](double u) {
      if (u <= u_c) return p.k_c * u * (1.0 - kCurvature * u / u_c);
      const double d = u - u_c;
      const double soft = 0.2 * p.k_c;
      if (d <= crush_length) return p.R_cb + soft * d;
      const double e = d - crush_length;
      const double ramp = std::min(e / transition, 1.0);
      // Stiffness rises linearly from 0.2 k_c to 1.1 k_c over the transition, then stays.
      const double stiff = 1.1 * p.k_c;
      const double in_transition =
          soft * std::min(e, transition) + 0.5 * (stiff - soft) * std::min(e, transition) * ramp;
      const double after = std::max(e - transition, 0.0) * stiff;
      return p.R_cb + soft * crush_length + in_transition + after;
    };
  } else {
    const double peak = cl::peak_shear_strength(p, spec.normal_force);
    const double residual = cl::residual_shear_strength(p, spec.normal_force);
    const double u_p = peak / (p.k_s * (1.0 - kCurvature));
    // Softening stage: about a fifth of the slip to the peak, then the residual plateau.
    const double softening = spec.normal_force > 0.0 ? 0.2 * u_p : 0.0;
    insert(u_p);
    force = [=](double u) {
      if (u <= u_p) return p.k_s * u * (1.0 - kCurvature * u / u_p);
      if (u < u_p + softening) return peak - (peak - residual) * (u - u_p) / softening;
      return residual;
    };
  }
  for (const double u : grid) {
    curve.displacement.push_back(u);
    curve.force.push_back(force(u));
  }
  return curve;
}

// A defect on a test the suite does not have would silently give a dataset without one.
void check_defect_names_a_test(const DefectiveSpecimen& defect, const std::vector<cl::RodTestSpec>& suite,
                               int replicates) {
  std::string ids;
  for (const auto& spec : suite) {
    for (int r = 0; r < replicates; ++r) {
      const auto id = condition_id(spec, r);
      if (id == defect.test_id) return;
      ids += (ids.empty() ? "" : ", ") + id;
    }
  }
  throw std::invalid_argument("the defective specimen '" + defect.test_id +
                              "' is not a test of this suite (its tests: " + ids + ")");
}

// The specimen's effects: bond_rolling's k_r and M_b0 scatter as the stiffnesses and strengths do.
std::vector<cl::ActiveEffect> specimen_effects(const SyntheticOptions& o, SplitMix64& rng) {
  auto effects = o.effects;
  if (o.noise_free) return effects;
  for (auto& e : effects) {
    if (e.effect->name() != "bond_rolling") continue;
    const auto parameters = e.effect->parameters();
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      if (parameters[i].name == "k_r") e.values[i] *= 1.0 + o.stiffness_scatter * rng.normal();
      if (parameters[i].name == "M_b0") e.values[i] *= 1.0 + o.strength_scatter * rng.normal();
    }
  }
  return effects;
}

// The rolling spring and the peak moment at F_n of the nominal law (bond_rolling's), for the paths.
std::pair<double, double> nominal_rolling(const SyntheticOptions& o, double f_n) {
  for (const auto& e : o.effects) {
    if (e.effect->name() != "bond_rolling") continue;
    const double k_r = e.values[0], m_b0 = e.values[1], m_r = e.values[2], n_r = e.values[3];
    const double m_b = f_n <= 0.0 ? m_b0 : m_b0 * std::pow(1.0 + m_r * f_n / o.law.R_tb, n_r);
    return {k_r, m_b};
  }
  throw std::invalid_argument("rotation tests need the effect bond_rolling among the dataset's effects");
}

// A torsion or shear_torsion path at a held F_n: the normal force first, then rotation (and slip, in
// proportion to reach R_sb/√2 and M_b/√2 together) to twice the nominal failure.
cl::RodPath rotation_path(const SyntheticOptions& o, cl::TestType type, double f_n, const std::string& id) {
  const auto [k_r, m_b] = nominal_rolling(o, f_n);
  const bool with_shear = type == cl::TestType::shear_torsion;
  const double share = with_shear ? 1.0 / std::sqrt(2.0) : 1.0;
  cl::RodPath path;
  path.name = id;
  path.type = type;
  cl::PathSegment load;
  load.steps = 1;
  load[cl::Dof::normal] = {cl::DofControl::Mode::force, f_n};
  cl::PathSegment twist;
  twist.steps = o.samples_per_test;
  twist[cl::Dof::normal] = {cl::DofControl::Mode::force, f_n};
  twist[cl::Dof::rotation] = {cl::DofControl::Mode::displacement, 2.0 * share * m_b / k_r};
  if (with_shear) {
    const double slip = 2.0 * share * cl::peak_shear_strength(o.law, f_n) / o.law.k_s;
    twist[cl::Dof::shear] = {cl::DofControl::Mode::displacement, slip};
  }
  path.segments = {load, twist};
  return path;
}

// One rotation test of a specimen: the path run through its law, from the sample with the normal
// force on; measurement noise on the shear force and the moment; the views the loader would make.
std::vector<MeasuredTest> rotation_test(const SyntheticOptions& o, cl::TestType type, double f_n,
                                        const std::string& id, const std::string& specimen, SplitMix64& rng) {
  const auto path = rotation_path(o, type, f_n, id);
  cl::BondParameters p = o.law;
  cl::RodTestSpec spec;
  spec.test_id = id;
  spec.type = type;
  spec.normal_force = f_n;
  p = specimen_law(o, spec, rng);
  const cl::ExtendedLaw law(p, specimen_effects(o, rng));
  const auto run = cl::run_path(law, path);
  MeasuredTest record;
  record.curve.test_id = id;
  record.curve.type = type;
  record.curve.normal_force = f_n;
  record.specimen = specimen;
  record.metadata["specimen"] = specimen;
  auto& r = record.rotation;
  for (std::size_t i = 1; i < run.samples.size(); ++i) {
    const auto& sample = run.samples[i];
    r.slip.push_back(std::fabs(sample.u_s));
    r.rotation.push_back(sample.theta);
    r.shear_force.push_back(sample.f_s);
    r.moment.push_back(sample.moment);
  }
  record.lines.assign(r.moment.size(), 0);
  if (!o.noise_free) {
    const auto largest = [](const std::vector<double>& v) {
      double m = 0.0;
      for (const double x : v) m = std::max(m, std::fabs(x));
      return m;
    };
    // The scales of this specimen's own curves (as the suite's noise takes the test's force scale).
    const double f_scale = type == cl::TestType::shear_torsion ? largest(r.shear_force) : 0.0;
    const double m_scale = largest(r.moment);
    const double f_sigma = o.noise_absolute + o.noise_relative * f_scale;
    const double m_sigma = o.noise_absolute * bondlab::paper::rod_radius + o.noise_relative * m_scale;
    if (type == cl::TestType::shear_torsion) {
      for (double& f : r.shear_force) f += f_sigma * rng.normal();
    }
    for (double& m : r.moment) m += m_sigma * rng.normal();
  }
  return rotation_views(record);
}

std::string rotation_id(cl::TestType type, double f_n, int replicate) {
  return fmt::format("{}{:g}kN-{}", type == cl::TestType::torsion ? "R" : "ST", f_n / 1e3,
                     static_cast<char>('a' + replicate));
}

Dataset make_dataset(const SyntheticOptions& options, bool paper_like) {
  Dataset dataset;
  dataset.source = paper_like ? "synthetic paper-like dataset" : "synthetic base-law dataset";
  SplitMix64 rng(options.seed);
  auto suite = cl::paper_suite(options.law, options.samples_per_test);
  if (!options.shear_normal_forces.empty()) {
    // Same grid as the paper's shear tests, at the requested normal forces.
    const auto shear = suite.back();
    suite.erase(std::remove_if(suite.begin(), suite.end(),
                               [](const auto& s) { return s.type == cl::TestType::shear; }),
                suite.end());
    for (const double f_n : options.shear_normal_forces) {
      auto spec = shear;
      spec.normal_force = f_n;
      suite.push_back(spec);
    }
  }
  if (options.defect) check_defect_names_a_test(*options.defect, suite, options.replicates);
  int specimen = 0;
  for (const auto& nominal : suite) {
    const double scale = nominal_scale(options.law, nominal);
    for (int r = 0; r < options.replicates; ++r) {
      auto spec = nominal;
      spec.test_id = condition_id(nominal, r);
      const auto law = specimen_law(options, spec, rng);
      const std::string name = fmt::format("rod-{:02d}", ++specimen);
      cl::RodCurve curve = paper_like ? paper_like_curve(law, spec)
                           : options.effects.empty()
                               ? cl::run_rod_test(cl::BondLaw(law), spec).curve
                               : cl::run_rod_test(cl::ExtendedLaw(law, options.effects), spec).curve;
      curve.test_id = spec.test_id;
      auto test = to_measured(std::move(curve), name);
      add_noise(test, options, scale, rng);
      dataset.tests.push_back(std::move(test));
    }
  }
  for (const double f_n : options.torsion_normal_forces) {
    for (const auto type : {cl::TestType::torsion, cl::TestType::shear_torsion}) {
      for (int r = 0; r < options.replicates; ++r) {
        const std::string name = fmt::format("rod-{:02d}", ++specimen);
        for (auto& view : rotation_test(options, type, f_n, rotation_id(type, f_n, r), name, rng))
          dataset.tests.push_back(std::move(view));
      }
    }
  }
  return dataset;
}

}  // namespace

double RisingFallingEnvelope::peak(double R_s0, double f_n) const {
  if (f_n <= 0.0) return R_s0;
  const double x = f_n / normal_force_at_max;
  return R_s0 + (peak_at_max - R_s0) * (2.0 * x - x * x);
}

namespace {

cl::ActiveEffect registered_effect(std::string_view name, std::vector<double> values = {}) {
  const auto* e = cl::EffectRegistry::instance().find(name);
  if (e == nullptr) throw std::invalid_argument("effect '" + std::string(name) + "' is not registered");
  if (values.empty()) {
    for (const auto& p : e->parameters()) values.push_back(p.typical);
  }
  return cl::ActiveEffect{e, std::move(values)};
}

// The defective specimen of the `defective-single` and `defective-pair` kinds: one of the shear tests
// of the paper's suite (F_n = 0 ... 8 kN, either replicate), drawn from the seed — so that the rates
// over seeds cover the ends of the envelope, where what the other tests say is an extrapolation,
// as well as its middle.
DefectiveSpecimen drawn_defect(std::uint64_t seed, int replicates) {
  constexpr double kShearForcesKn[] = {0.0, 2.0, 4.0, 6.0, 8.0};
  constexpr double kDefectStrengthFactor = 0.5;
  SplitMix64 rng(seed ^ 0xD1CE5EEDull);  // a stream of its own: the specimens' draws stay the seed's
  const double f_n = kShearForcesKn[rng.below(std::size(kShearForcesKn))];
  const char letter = static_cast<char>('a' + rng.below(static_cast<std::size_t>(replicates)));
  return {fmt::format("S{:g}kN-{}", f_n, letter), kDefectStrengthFactor};
}

// The kinds without a defect or an envelope of their own: scatter and effects.
bool apply_effect_kind(std::string_view kind, SyntheticOptions& o) {
  if (kind == "prepeak-scatter") {
    o.stiffness_scatter = o.strength_scatter = 0.05;
    o.replicates = 3;
    o.effects = {registered_effect("prepeak_nonlinearity")};
  } else if (kind == "three-effects") {
    o.effects = {registered_effect("shear_softening"), registered_effect("crush_restiffening"),
                 registered_effect("residual_cohesion", {350.0})};
  } else if (kind == "four-effects") {
    o.effects = {registered_effect("shear_softening"), registered_effect("crush_restiffening"),
                 registered_effect("residual_cohesion", {350.0}), registered_effect("prepeak_nonlinearity")};
  } else if (kind == "specimen-scatter") {
    o.strength_scatter = 0.04;
  } else if (kind == "shear-torsion") {
    o.effects = {registered_effect("bond_rolling")};
    o.torsion_normal_forces = {0.0, 2000.0, 4000.0, 8000.0};
  } else {
    return false;
  }
  return true;
}

}  // namespace

SyntheticOptions lab_like_options(std::string_view kind, std::uint64_t seed) {
  // The noise of a lab logger on a 10 kN load cell: 15 N plus 0.5 % of the test's force scale.
  constexpr double kLabNoiseAbsolute = 15.0;
  constexpr double kLabNoiseRelative = 0.005;
  // An ordinary batch's strength scatter, beside which the defective specimen of the `defective-single`
  // and `defective-pair` kinds is sought.
  constexpr double kBatchStrengthScatter = 0.04;
  SyntheticOptions o;
  o.seed = seed;
  o.noise_absolute = kLabNoiseAbsolute;
  o.noise_relative = kLabNoiseRelative;
  if (kind == "defective-specimen") {
    o.defect = DefectiveSpecimen{"S4kN-b", 0.5};
  } else if (kind == "defective-single" || kind == "defective-pair") {
    o.replicates = kind == "defective-single" ? 1 : 2;
    o.strength_scatter = kBatchStrengthScatter;
    o.defect = drawn_defect(seed, o.replicates);
  } else if (kind == "rising-falling-envelope") {
    o.stiffness_scatter = o.strength_scatter = 0.02;
    o.envelope = RisingFallingEnvelope{};
  } else if (!apply_effect_kind(kind, o)) {
    std::string known;
    for (const auto k : kLabLikeKinds) known += (known.empty() ? "" : ", ") + std::string(k);
    throw std::invalid_argument("unknown lab-like kind '" + std::string(kind) + "' (known: " + known + ")");
  }
  return o;
}

Dataset make_base_dataset(const SyntheticOptions& options) { return make_dataset(options, false); }
Dataset make_paper_like_dataset(const SyntheticOptions& options) { return make_dataset(options, true); }

void write_dataset_csv(const std::filesystem::path& path, const Dataset& dataset) {
  const bool rotation = std::any_of(dataset.tests.begin(), dataset.tests.end(),
                                    [](const MeasuredTest& t) { return t.is_rotation_test(); });
  write_file_atomically(path, [&](std::ostream& out) {
    out << (rotation
                ? "test_id,test_type,normal_force_N,displacement_m,force_N,rotation_rad,moment_Nm,specimen\n"
                : "test_id,test_type,normal_force_N,displacement_m,force_N,specimen\n");
    for (const auto& test : dataset.tests) {
      const auto& c = test.curve;
      const std::string type(cl::to_string(c.type));
      if (!test.is_rotation_test()) {
        for (std::size_t i = 0; i < c.force.size(); ++i) {
          fmt::print(out, "{},{},{:.10g},{:.10g},{:.10g},{}{}\n", c.test_id, type, c.normal_force,
                     c.displacement[i], c.force[i], rotation ? "0,0," : "", test.specimen);
        }
        continue;
      }
      // A rotation test's rows once, from its first view (a shear_torsion test's moment view follows).
      if (test.is_moment() && c.type == cl::TestType::shear_torsion) continue;
      const auto& r = test.rotation;
      const std::string& id = test.source_test.empty() ? c.test_id : test.source_test;
      for (std::size_t i = 0; i < r.moment.size(); ++i) {
        fmt::print(out, "{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{}\n", id, type, c.normal_force,
                   r.slip[i], r.shear_force[i], r.rotation[i], r.moment[i], test.specimen);
      }
    }
  });
}

}  // namespace bondlab::calibration
