#include "bondlab/specimen/diagnosis.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <ostream>

#include "bondlab/common/html_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/effect.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/specimen/diagnosis_html.hpp"
#include "diagnosis_report.hpp"

namespace bondlab::specimen {
namespace {

namespace fs = std::filesystem;
namespace cl = bondlab::contactlaw;

// Generation 0's other points lie within this many box widths of the model's best in its own keys.
constexpr double kBaseSpread = 0.1;

std::string exact(double v) { return fmt::format("{:.17g}", v); }

// The default range of a switchable parameter: from its zero towards its typical value, four times
// as far (the declared bounds are the law's admissible values, often decades wider than a DEM fit
// can search: k_r up to 1e7 N·m/rad).
FreeParameter default_range(const std::string& effect, const cl::EffectParameter& p) {
  const double far = p.zero + kRangeTypicals * (p.typical - p.zero);
  const double low = std::max(p.lower, std::min(p.zero, far)),
               high = std::min(p.upper, std::max(p.zero, far));
  return parse_free_parameter("effects." + effect + "." + p.name + "=" + exact(low) + ":" + exact(high));
}

CandidateEffect candidate_effect(const cl::Effect& effect, const std::vector<FreeParameter>& ranges) {
  CandidateEffect c{std::string(effect.name()), {}, {}};
  for (const auto& p : effect.parameters()) {
    if (!p.choices.empty() || p.typical == p.zero) continue;  // a choice or a shape, not a switch
    const std::string key = "effects." + c.name + "." + p.name;
    const auto given =
        std::find_if(ranges.begin(), ranges.end(), [&](const auto& r) { return r.key == key; });
    c.parameters.push_back(given != ranges.end() ? *given : default_range(c.name, p));
    c.zero.push_back(p.zero);
    if (p.zero < c.parameters.back().low || p.zero > c.parameters.back().high)
      throw InputError("--candidate-range " + key +
                       ": the range must hold the value that switches the effect off (" + exact(p.zero) +
                       "), where the candidate's fit starts");
  }
  return c;
}

// The unit-box point of SI values in these parameters' boxes.
std::vector<double> to_unit(const std::vector<FreeParameter>& free, const std::vector<double>& x) {
  std::vector<double> u;
  for (std::size_t k = 0; k < free.size(); ++k)
    u.push_back(std::clamp((x.at(k) - free[k].low) / (free[k].high - free[k].low), 0.0, 1.0));
  return u;
}

std::string free_text(const FreeParameter& p) { return p.key + "=" + exact(p.low) + ":" + exact(p.high); }

std::vector<CurveSet> best_curves(const SpecimenSetup& setup, const FitResult& fit, const fs::path& dir) {
  const auto& best = fit.evaluations.at(fit.best);
  return read_candidates(setup, dir / "generations" / fmt::format("{:03d}", best.generation))
      .at(best.candidate)
      .curves;
}

std::string fit_name(const std::vector<std::string>& effects) {
  std::string name;
  for (const auto& e : effects) name += (name.empty() ? "" : "+") + e;
  return name.empty() ? "base" : name;
}

ModelState model_of(const SpecimenSetup& setup, const FitResult& fit, const fs::path& dir,
                    std::vector<std::string> effects) {
  ModelState m;
  m.effects = std::move(effects);
  for (const auto& p : setup.free) m.free.push_back(free_text(p)), m.keys.push_back(p.key);
  const auto& best = fit.evaluations.at(fit.best);
  m.values = best.x;
  m.misfit = best.misfit;
  m.curves = best_curves(setup, fit, dir);
  m.runs = {dir / "generations" / fmt::format("{:03d}", best.generation), best.candidate,
            "the effect off: the model " + fit_name(m.effects) + " at its best"};
  return m;
}

struct Context {
  const SpecimenDiagnosisOptions& options;
  std::ostream& report;
  NoiseModel noise;
  std::size_t evaluations = 0;  // candidate points run, all fits together
};

// A candidate's fit on top of `model`: its setup, its directory and its search's options.
struct CandidateFit {
  std::vector<std::string> effects;
  SpecimenSetup setup;
  fs::path dir;
  FitOptions options;
};

CandidateFit prepare_fit(const Context& c, const ModelState& model, const CandidateEffect& effect) {
  auto effects = model.effects;
  effects.push_back(effect.name);
  auto free = model.free;
  for (const auto& p : effect.parameters) free.push_back(free_text(p));
  CandidateFit f{effects, load_setup(c.options.measured, c.options.campaign, free),
                 c.options.out / "fits" / fit_name(effects), c.options.fit};
  const std::vector<FreeParameter> own(f.setup.free.begin(), f.setup.free.begin() + model.keys.size());
  auto start = to_unit(own, model.values);
  auto top = start;
  for (std::size_t k = 0; k < effect.parameters.size(); ++k) {
    start.push_back(to_unit({effect.parameters[k]}, {effect.zero[k]}).front());
    top.push_back(1.0);
  }
  f.options.generations = c.options.candidate_generations;
  f.options.initial = {start, top};  // the effect off (the model itself), the effect at its largest
  f.options.spread.assign(model.keys.size(), kBaseSpread);
  f.options.spread.resize(f.setup.free.size(), 1.0);
  f.options.noise = c.noise;
  f.options.samples_root = c.options.out;
  f.options.start_runs = model.runs;  // the effect off is the model itself
  return f;
}

struct CandidateOutcome {
  CandidateResult result;
  ModelState model;  // the model with this effect, at the fit's best
};

CandidateOutcome fit_candidate(Context& c, const ModelState& model, const CandidateEffect& effect,
                               int round) {
  const auto f = prepare_fit(c, model, effect);
  c.report << "\ncandidate " << effect.name
           << (model.effects.empty() ? "" : " (added to " + fit_name(model.effects) + ")") << ": "
           << f.setup.free.size() << " free parameters, in " << f.dir.string() << "\n";
  const auto fit = run_fit(f.setup, f.options, f.dir, c.report);
  c.evaluations += fit.evaluations.size() - 1;  // generation 0's start point: the model's runs
  CandidateOutcome out{{}, model_of(f.setup, fit, f.dir, f.effects)};
  auto& r = out.result;
  r.round = round;
  r.effect = effect.name;
  r.model = model.effects;
  r.dir = f.dir;
  r.ok = true;
  r.keys = out.model.keys;
  r.values = out.model.values;
  r.objective = out.model.misfit.objective;
  r.extra_parameters = effect.parameters.size();
  r.delta_objective = r.objective - model.misfit.objective;
  const double n = static_cast<double>(std::max<std::size_t>(model.misfit.terms, 1));
  r.delta_bic = r.delta_objective + static_cast<double>(r.extra_parameters) * std::log(n);
  const auto zero = read_candidates(f.setup, f.dir / "generations" / "000");
  if (zero.at(0).ok && zero.at(1).ok)
    r.at_top = signature(f.setup.curves, zero[0].curves, zero[1].curves, c.noise, f.setup.residual_window);
  r.identifiable = r.at_top.z2 >= 1.0;
  r.evaluations = fit.evaluations.size();
  return out;
}

// One round of the forward selection: every remaining candidate fitted on top of `model`; the index
// (into `remaining`) of the one selected, if any.
std::optional<std::size_t> selection_round(Context& c, SpecimenDiagnosis& d, ModelState& model,
                                           const std::vector<CandidateEffect>& remaining, int round) {
  std::optional<std::size_t> chosen;
  std::vector<CandidateOutcome> outcomes;
  for (std::size_t k = 0; k < remaining.size(); ++k) {
    outcomes.push_back(fit_candidate(c, model, remaining[k], round));
    const auto& r = outcomes.back().result;
    fmt::print(c.report,
               "  {}: objective {:.4g} -> {:.4g}, dBIC {:+.2f}; its largest effect moves the curves by z^2 "
               "{:.3g}{}\n",
               r.effect, model.misfit.objective, r.objective, r.delta_bic, r.at_top.z2,
               r.identifiable ? "" : " (within the specimen scatter: not identifiable from these data)");
    const bool eligible = r.identifiable && r.delta_bic < kSelectionBic;
    if (eligible && (!chosen || r.delta_bic < outcomes[*chosen].result.delta_bic)) chosen = k;
  }
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    outcomes[k].result.selected = chosen && *chosen == k;
    d.candidates.push_back(outcomes[k].result);
  }
  if (chosen) model = outcomes[*chosen].model;
  return chosen;
}

}  // namespace

std::vector<CandidateEffect> candidate_effects(const std::vector<std::string>& names,
                                               const std::vector<std::string>& ranges) {
  std::vector<FreeParameter> parsed;
  for (const auto& text : ranges) {
    FreeParameter p;
    try {
      p = parse_free_parameter(text);
    } catch (const InputError& error) {
      throw InputError("--candidate-range " + text + ": " + error.message());
    }
    if (p.key.rfind("effects.", 0) != 0)
      throw InputError("--candidate-range " + p.key +
                       ": a candidate's range is of an effect parameter, effects.NAME.PARAM");
    parsed.push_back(std::move(p));
  }
  std::vector<const cl::Effect*> effects;
  if (names.empty()) effects = cl::EffectRegistry::instance().all();
  for (const auto& name : names) {
    const auto* e = cl::EffectRegistry::instance().find(name);
    if (e == nullptr)
      throw InputError("--effects: unknown effect '" + name +
                       "'; known: " + cl::EffectRegistry::instance().names());
    effects.push_back(e);
  }
  std::vector<CandidateEffect> out;
  for (const auto* e : effects) {
    auto c = candidate_effect(*e, parsed);
    if (c.parameters.empty() && !names.empty())
      throw InputError("--effects " + c.name +
                       ": no parameter of it switches it on (its parameters are choices or shapes), so a DEM "
                       "fit cannot free it");
    if (!c.parameters.empty()) out.push_back(std::move(c));
  }
  for (const auto& p : parsed) {
    const bool used = std::any_of(out.begin(), out.end(), [&](const auto& c) {
      return std::any_of(c.parameters.begin(), c.parameters.end(),
                         [&](const auto& q) { return q.key == p.key; });
    });
    if (!used)
      throw InputError("--candidate-range " + p.key + ": not a switchable parameter of a candidate effect");
  }
  return out;
}

Signature signature(const std::vector<campaign::MeasuredCurve>& measured, const std::vector<CurveSet>& a,
                    const std::vector<CurveSet>& b, const NoiseModel& noise, double residual_window) {
  Signature out;
  for (std::size_t k = 0; k < measured.size(); ++k) {
    const auto segments = campaign::measured_segments(measured[k], residual_window);
    for (const bool volumetric : {false, true}) {
      const auto ma = mean_curve(measured[k], a.at(k), volumetric),
                 mb = mean_curve(measured[k], b.at(k), volumetric);
      for (const auto segment : campaign::kCurveSegments) {
        const auto* term = noise.find(measured[k].sigma3, segment);
        if (term == nullptr) continue;
        const double sd = volumetric ? term->total_volumetric : term->total_q;
        double sum = 0.0;
        std::size_t n = 0;
        for (std::size_t i = 0; i < segments.size(); ++i)
          if (segments[i] == segment && std::isfinite(ma[i]) && std::isfinite(mb[i]))
            sum += (ma[i] - mb[i]) * (ma[i] - mb[i]) / (sd * sd), ++n;
        const double z2 = n ? sum / static_cast<double>(n) : 0.0;
        if (z2 > out.z2) out = {z2, measured[k].sigma3, segment, volumetric};
      }
    }
  }
  return out;
}

SpecimenDiagnosis diagnose_specimens(const SpecimenDiagnosisOptions& options, std::ostream& report) {
  check_output_directory(options.out, "--out");
  if (!options.html.empty()) html::check_page_path(options.html, "--html");  // before hours of runs
  auto candidates = candidate_effects(options.effects, options.candidate_ranges);
  const auto setup = load_setup(options.measured, options.campaign, options.free);
  for (const auto& c : candidates)
    for (const auto& p : c.parameters)
      for (const auto& f : setup.free)
        if (f.key == p.key)
          throw InputError("--free " + f.key +
                           ": also a candidate effect's parameter; leave it to the candidate");
  for (const auto& c : candidates) {
    // Every candidate's setup checked now, before hours of the base fit (one σ3 and a strength
    // parameter, say).
    auto free = options.free;
    for (const auto& p : c.parameters) free.push_back(free_text(p));
    (void)load_setup(options.measured, options.campaign, free);
  }
  const OutputLock lock(options.out);
  report << "bondlab diagnose --triaxial: " << setup.curves.size() << " measured curves, "
         << setup.free.size() << " base free parameters, " << candidates.size() << " candidate effects, "
         << setup.replicates() << " replicate sample(s) per candidate\n\nbase fit, in "
         << (options.out / "fits" / "base").string() << "\n";
  auto base_options = options.fit;
  base_options.samples_root = options.out;
  const auto base_fit = run_fit(setup, base_options, options.out / "fits" / "base", report);
  Context c{options, report, base_fit.noise, base_fit.evaluations.size()};
  SpecimenDiagnosis d;
  d.noise = base_fit.noise;
  d.base = model_of(setup, base_fit, options.out / "fits" / "base", {});
  auto model = d.base;
  for (int round = 1; round <= options.max_effects && !candidates.empty(); ++round) {
    const auto chosen = selection_round(c, d, model, candidates, round);
    if (!chosen) break;
    d.missing_effects.push_back(candidates[*chosen].name);
    candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(*chosen));
  }
  d.final_model = model;
  finish_diagnosis(d, setup, c.evaluations);
  OutputSet outputs(options.out);
  write_diagnosis_json(outputs.staging() / "report.json", d, setup);
  outputs.commit();
  write_diagnosis_text(report, d, setup);
  report << "wrote " << (options.out / "report.json").string() << " (" << d.dem_runs << " DEM runs)\n";
  if (!options.html.empty()) {
    html::write_page(options.html, specimen_diagnosis_html(d, setup));
    report << "wrote " << options.html.string() << " (the diagnosis as one HTML page)\n";
  }
  return d;
}

}  // namespace bondlab::specimen
