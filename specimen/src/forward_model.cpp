#include "bondlab/specimen/forward_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <toml.hpp>

#include "bondlab/campaign/runner.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/file_link.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/campaign_file.hpp"

namespace bondlab::specimen {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError({file.string(), 0, 0}, "cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string exact(double v) { return fmt::format("{:.17g}", v); }

std::string kpa(double pa) { return fmt::format("{:g} kPa", pa / 1e3); }

void check_curves(const fs::path& file, const std::vector<campaign::MeasuredCurve>& curves) {
  for (const auto& c : curves) {
    const std::string where = "the curve at sigma3 = " + kpa(c.sigma3);
    if (c.axial_strain.size() < 3)
      throw InputError({file.string(), 0, 0}, where + " has " + std::to_string(c.axial_strain.size()) +
                                                  " points; a calibration needs 3 or more per curve");
    if (!(c.axial_strain.back() > c.axial_strain.front()))
      throw InputError({file.string(), 0, 0}, where + ": axial_strain does not increase");
  }
}

// The σ3 axis (from the measured curves, in their order) and the axis of candidates.
std::string axes_text(const SpecimenSetup& setup, const std::vector<std::vector<double>>& candidates,
                      bool with_sigma3) {
  std::string out = "\n[[axis]]\nname = \"candidate\"\nkeys = [";
  for (const auto& p : setup.free) out += (&p == &setup.free.front() ? "\"" : ", \"") + p.key + "\"";
  out += "]\nvalues = [\n";
  for (const auto& x : candidates) {
    out += "  [";
    for (std::size_t k = 0; k < setup.free.size(); ++k)
      out += (k ? ", " : "") + setup.free[k].toml_value(x.at(k));
    out += "],\n";
  }
  out += "]\n";
  if (with_sigma3) {
    out += "\n[[axis]]\nkey = \"sigma3\"\nvalues = [";
    for (const auto& c : setup.curves)
      out += (&c == &setup.curves.front() ? "\"" : ", \"") + exact(c.sigma3) + "Pa\"";
    out += "]\n";
  }
  return out;
}

toml::value parse_toml(const std::string& text, const std::string& name) {
  std::istringstream stream(text);
  try {
    return toml::parse(stream, name);
  } catch (const toml::syntax_error& error) {
    const auto l = error.location();
    throw InputError({name, l.line(), l.column()}, "TOML syntax error");
  }
}

// C.toml may vary σ3 (matching the measured curves) and nothing else: the candidates are the axis.
const toml::value* sigma3_axis(const toml::value& root, const std::string& name) {
  if (!root.is_table() || !root.contains("axis") || !root.at("axis").is_array()) return nullptr;
  const toml::value* found = nullptr;
  for (const auto& axis : root.at("axis").as_array()) {
    const auto l = axis.location();
    const std::string key = axis.is_table() && axis.contains("key") && axis.at("key").is_string()
                                ? axis.at("key").as_string().str
                                : std::string("(a named axis)");
    if (key != "sigma3" && key != "biaxial.sigma3")
      throw InputError(
          {name, l.line(), l.column()},
          "axis " + key +
              ": a calibration's campaign varies only sigma3 (from the measured curves) "
              "and the candidates; remove the axis, set the value in [run], or make it a --free key");
    found = &axis;
  }
  return found;
}

void check_sigma3_axis(const SpecimenSetup& setup, const toml::value* axis_table) {
  const auto* axis = setup.base.axis("biaxial.sigma3");
  if (axis == nullptr || axis_table == nullptr) return;
  std::vector<double> given, measured;
  for (const auto& v : axis->values) given.push_back(v.si);
  for (const auto& c : setup.curves) measured.push_back(c.sigma3);
  std::sort(given.begin(), given.end());
  std::sort(measured.begin(), measured.end());
  const bool same = given.size() == measured.size() &&
                    std::equal(given.begin(), given.end(), measured.begin(), [](double a, double b) {
                      return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b));
                    });
  if (same) return;
  std::string g, m;
  for (const double v : given) g += (g.empty() ? "" : ", ") + kpa(v);
  for (const double v : measured) m += (m.empty() ? "" : ", ") + kpa(v);
  const auto l = axis_table->location();
  throw InputError({setup.campaign_file.string(), l.line(), l.column()},
                   "the sigma3 axis (" + g + ") does not match the measured curves' sigma3 (" + m + ") of " +
                       setup.measured_file.string() +
                       "; remove the axis (the measured sigma3 are used) or make them match");
}

// An [[override]] that sets a free key would overrule the candidates' values.
void check_overrides(const SpecimenSetup& setup) {
  for (const auto& o : setup.base.overrides)
    for (const auto& assignment : o.set)
      for (const auto& p : setup.free)
        if (assignment.rfind(p.key + "=", 0) == 0)
          throw InputError({setup.campaign_file.string(), 0, 0},
                           "an [[override]] sets " + p.key + ", which is free (--free " + p.key +
                               "): it would overrule the candidates' values");
}

// With one σ3 the envelope (cohesion and friction) cannot be told apart: name what cannot be identified.
void check_identifiable(const SpecimenSetup& setup) {
  if (setup.curves.size() > 1) return;
  std::vector<std::string> strength;
  for (const auto& p : setup.free)
    if (p.sets_strength()) strength.push_back(p.key);
  if (strength.size() < 2) return;
  std::string names;
  for (const auto& k : strength) names += (names.empty() ? "" : ", ") + k;
  throw InputError(
      {setup.measured_file.string(), 0, 0},
      "one sigma3 only (" + kpa(setup.curves.front().sigma3) + "): the free parameters " + names +
          " all set the strength, and their effects on a single curve trade off against each other "
          "(the envelope's cohesion and friction need curves at two sigma3 or more); " +
          names + " cannot be identified together from these data: fix all but one of them or add curves");
}

// C.toml's own text with its paths absolute and its axes removed (toml11 keeps the values exact).
std::string portable_campaign(const toml::value& parsed, const fs::path& file) {
  toml::value root = parsed;
  const auto base = fs::absolute(file).parent_path();
  const auto absolutise = [&](const char* table, const char* key) {
    if (!root.contains(table) || !root.at(table).is_table() || !root.at(table).contains(key)) return;
    auto& v = root.as_table()[table].as_table()[key];
    if (v.is_string()) v = (base / fs::path(v.as_string().str)).lexically_normal().string();
  };
  absolutise("sample", "config");
  absolutise("sample", "file");
  absolutise("run", "config");
  root.as_table().erase("axis");
  std::ostringstream out;
  out << "# made from " << fs::absolute(file).string() << " by the specimen-level calibration\n" << root;
  return out.str();
}

}  // namespace

std::vector<double> SpecimenSetup::centre() const {
  std::vector<double> x;
  for (const auto& p : free) x.push_back(p.settable(0.5 * (p.low + p.high)));
  return x;
}

SpecimenSetup load_setup(const fs::path& measured, const fs::path& campaign_file,
                         const std::vector<std::string>& free) {
  SpecimenSetup setup;
  setup.measured_file = measured;
  setup.campaign_file = campaign_file;
  setup.curves = campaign::read_measured(measured);
  check_curves(measured, setup.curves);
  setup.free = parse_free_parameters(free);
  check_identifiable(setup);
  const std::string text = read_text(campaign_file);
  const auto root = parse_toml(text, campaign_file.string());
  const auto* axis_table = sigma3_axis(root, campaign_file.string());
  // Validated as written (errors name C.toml's lines), with the candidates' axis appended after its end.
  setup.base = campaign::load_plan_text(
      campaign_file, text + "\n" + axes_text(setup, {setup.centre()}, !axis_table), {}, {});
  setup.residual_window = setup.base.residual_window;
  check_sigma3_axis(setup, axis_table);
  check_overrides(setup);
  setup.campaign_toml = portable_campaign(root, campaign_file);
  return setup;
}

std::string candidates_campaign(const SpecimenSetup& setup,
                                const std::vector<std::vector<double>>& candidates) {
  return setup.campaign_toml + axes_text(setup, candidates, true);
}

namespace {

// The replicate samples, prepared once under `root` and linked into the campaign's directory.
void share_samples(const campaign::Plan& plan, const fs::path& root, const fs::path& dir) {
  if (!plan.prepares_samples()) return;
  std::vector<std::size_t> all(plan.seeds.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  campaign::prepare_samples(plan, root, {}, all);
  fs::create_directories(dir / "samples");
  for (std::size_t k = 0; k < all.size(); ++k) {
    const auto from = campaign::sample_path(plan, root, k), to = campaign::sample_path(plan, dir, k);
    if (!fs::exists(to)) link_or_copy_file(from, to);
  }
}

CandidateRuns read_candidate(const campaign::Plan& plan, const fs::path& dir, std::size_t candidate,
                             std::size_t curves) {
  const auto cand_axis = *plan.axis_index("candidate"), s3_axis = *plan.axis_index("biaxial.sigma3");
  CandidateRuns out;
  out.ok = true;
  out.curves.resize(curves);
  for (const auto& run : plan.runs) {
    if (run.values[cand_axis] != candidate) continue;
    auto& set = out.curves.at(run.values[s3_axis]);
    set.sigma3 = plan.axes[s3_axis].values[run.values[s3_axis]].si;
    if (!out.ok) continue;
    const auto run_dir = campaign::run_directory(dir, run);
    const auto marker = campaign::read_marker(run_dir);
    if (marker.state != campaign::RunState::done) {
      out.ok = false;
      out.reason =
          "run " + run.name + ": " + (marker.state == campaign::RunState::failed ? marker.reason : "not run");
      continue;
    }
    set.replicates.push_back(dem::read_result_series(run_dir / "results.h5"));
  }
  return out;
}

// The known candidates' runs taken from their campaigns: each run of candidate c here from the run
// of the known candidate with the same σ3 and sample seed there.
void adopt_known(const campaign::Plan& plan, const fs::path& dir,
                 const std::map<std::size_t, KnownRuns>& known) {
  if (known.empty()) return;
  const auto cand_axis = *plan.axis_index("candidate"), s3_axis = *plan.axis_index("biaxial.sigma3");
  for (const auto& entry : known) {
    const std::size_t candidate = entry.first;
    const KnownRuns& from = entry.second;  // (clang 14 lets no lambda capture a structured binding)
    const auto source = campaign::load_plan(from.dir / "campaign.toml", {}, {});
    const auto source_cand = *source.axis_index("candidate"),
               source_s3 = *source.axis_index("biaxial.sigma3");
    for (const auto& run : plan.runs) {
      if (run.values[cand_axis] != candidate) continue;
      const double sigma3 = plan.axes[s3_axis].values[run.values[s3_axis]].si;
      const auto match =
          std::find_if(source.runs.begin(), source.runs.end(), [&](const campaign::RunSpec& r) {
            return r.values[source_cand] == from.candidate &&
                   source.axes[source_s3].values[r.values[source_s3]].si == sigma3 &&
                   r.seed_index == run.seed_index;  // the same setup: the same samples in order
          });
      if (match == source.runs.end())
        throw std::logic_error("the known runs in " + from.dir.string() + " have no run at sigma3 " +
                               exact(sigma3) + " Pa on sample " + std::to_string(run.seed_index + 1));
      campaign::adopt_run(plan, run, dir, campaign::run_directory(from.dir, *match), from.why);
    }
  }
}

}  // namespace

CandidatesOutcome run_candidates(const SpecimenSetup& setup,
                                 const std::vector<std::vector<double>>& candidates, const fs::path& dir,
                                 const fs::path& samples_root, campaign::CampaignOptions settings,
                                 std::ostream& report, const std::map<std::size_t, KnownRuns>& known) {
  fs::create_directories(dir);
  const auto config = dir / "campaign.toml";
  const std::string text = candidates_campaign(setup, candidates);
  const auto plan = campaign::load_plan_text(config, text, {}, {});
  if (fs::exists(config)) {
    std::ifstream in(config, std::ios::binary);
    std::stringstream existing;
    existing << in.rdbuf();
    if (existing.str() != text)
      throw InputError({config.string(), 0, 0},
                       "this campaign holds other candidates than the calibration's now (another seed, "
                       "population, box or campaign file?); use another --out directory");
  } else {
    write_file_atomically(config, [&](std::ostream& o) { o << text; });
  }
  share_samples(plan, samples_root, dir);
  adopt_known(plan, dir, known);
  settings.config = config;
  settings.out = dir;
  CandidatesOutcome out;
  out.campaign = campaign::run_campaign(settings, report);
  for (std::size_t c = 0; c < candidates.size(); ++c)
    out.candidates.push_back(read_candidate(plan, dir, c, setup.curves.size()));
  return out;
}

std::vector<CandidateRuns> read_candidates(const SpecimenSetup& setup, const fs::path& dir) {
  const auto plan = campaign::load_plan(dir / "campaign.toml", {}, {});
  std::vector<CandidateRuns> out;
  for (std::size_t c = 0; c < plan.axis("candidate")->values.size(); ++c)
    out.push_back(read_candidate(plan, dir, c, setup.curves.size()));
  return out;
}

std::vector<CandidateMisfit> evaluate_candidates(const SpecimenSetup& setup, const NoiseModel& noise,
                                                 const std::vector<std::vector<double>>& candidates,
                                                 const fs::path& dir, const fs::path& samples_root,
                                                 const campaign::CampaignOptions& settings,
                                                 std::ostream& report) {
  const auto runs = run_candidates(setup, candidates, dir, samples_root, settings, report);
  std::vector<CandidateMisfit> out;
  for (const auto& c : runs.candidates) {
    CandidateMisfit m{c.ok, c.reason, {}};
    if (c.ok) m.misfit = misfit(setup.curves, c.curves, noise, setup.residual_window);
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace bondlab::specimen
