#include "bondlab/specimen/synthetic.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <toml.hpp>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/campaign/plan.hpp"
#include "bondlab/campaign/runner.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/campaign_file.hpp"
#include "bondlab/specimen/free_parameter.hpp"

namespace bondlab::specimen {
namespace {

namespace fs = std::filesystem;

std::string exact(double v) { return fmt::format("{:.17g}", v); }

toml::value parse_campaign(const fs::path& file) {
  try {
    return toml::parse(file.string());
  } catch (const toml::syntax_error& error) {
    const auto l = error.location();
    throw InputError({file.string(), l.line(), l.column()}, "TOML syntax error");
  } catch (const std::runtime_error& error) {
    throw InputError({file.string(), 0, 0}, error.what());
  }
}

// C.toml for the one specimen: its seed, the hidden values in [run], a σ3 axis.
std::string specimen_campaign(const SyntheticTriaxialOptions& o, std::vector<double>& sigma3) {
  toml::value root = parse_campaign(o.campaign);
  const auto plan = campaign::load_plan(o.campaign, {}, {});  // checked as written
  for (const auto seed : plan.seeds)
    if (seed == o.seed)
      throw InputError("--seed " + std::to_string(o.seed) + ": one of " + o.campaign.string() +
                       "'s replicate seeds; the measured-like specimen must be one that no fit uses");
  if (!plan.prepares_samples())
    throw InputError({o.campaign.string(), 0, 0}, "[sample] must be config + seeds, not a file");
  for (const auto& axis : plan.axes) {
    if (!axis.is_sigma3())
      throw InputError({o.campaign.string(), 0, 0}, "axis " + axis.key + ": only a sigma3 axis is allowed");
    if (sigma3.empty())
      for (const auto& v : axis.values) sigma3.push_back(v.si);
  }
  if (sigma3.empty())
    throw InputError("--sigma3: give the confining stresses (or a sigma3 axis in the campaign file)");
  const auto base = fs::absolute(o.campaign).parent_path();
  auto& sample = root.as_table()["sample"].as_table();
  if (sample.count("config"))
    sample["config"] = (base / sample["config"].as_string().str).lexically_normal().string();
  sample["seeds"] = toml::array{static_cast<toml::integer>(o.seed)};
  auto& run = root.as_table()["run"];
  if (!run.is_table()) run = toml::table{};
  auto& table = run.as_table();
  if (table.count("config"))
    table["config"] = (base / table["config"].as_string().str).lexically_normal().string();
  if (!table.count("set")) table["set"] = toml::array{};
  if (!table.count("effects")) table["effects"] = toml::table{};
  const auto effect_table = [&](const std::string& name) -> toml::table& {
    auto& entry = table["effects"].as_table()[name];
    if (!entry.is_table()) entry = toml::table{};
    return entry.as_table();
  };
  for (const auto& [name, values] : o.effects)
    for (const auto& [parameter, value] : values) effect_table(name)[parameter] = value;
  for (const auto& text : o.set) {
    const auto p = parse_parameter_value(text);
    const double v = p.settable(p.low);
    if (p.key == "rtb") {
      table["rtb"] = exact(v) + "N";
    } else if (p.key.rfind("effects.", 0) == 0) {
      const auto second = p.key.find('.', 8);
      effect_table(p.key.substr(8, second - 8))[p.key.substr(second + 1)] = v;
    } else {
      table["set"].as_array().push_back(toml::value(p.key + "=" + exact(v)));
    }
  }
  if (table["effects"].as_table().empty()) table.erase("effects");
  root.as_table().erase("axis");
  std::ostringstream out;
  out << root << "\n[[axis]]\nkey = \"sigma3\"\nvalues = [";
  for (std::size_t k = 0; k < sigma3.size(); ++k) out << (k ? ", \"" : "\"") << exact(sigma3[k]) << "Pa\"";
  out << "]\n";
  return out.str();
}

// A standard normal deviate from two 53-bit fractions (Box–Muller: the same on every platform).
double normal(std::mt19937_64& engine) {
  const double u1 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(engine() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace

void synthesise_triaxial(const SyntheticTriaxialOptions& o, std::ostream& report) {
  std::vector<double> sigma3 = o.sigma3;
  const std::string text = specimen_campaign(o, sigma3);
  const fs::path dir = o.out.string() + ".campaign";
  fs::create_directories(dir);
  const auto config = dir / "campaign.toml";
  write_file_atomically(config, [&](std::ostream& s) { s << text; });
  const auto plan = campaign::load_plan(config, {}, {});
  auto settings = o.runs;
  settings.config = config;
  settings.out = dir;
  std::ofstream log(dir / "campaign.log", std::ios::app);  // the campaign's own report
  (void)campaign::run_campaign(settings, log);
  std::mt19937_64 engine(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::ostringstream csv;
  csv << "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n";
  for (const auto& run : plan.runs) {
    const auto run_dir = campaign::run_directory(dir, run);
    const auto marker = campaign::read_marker(run_dir);
    if (marker.state != campaign::RunState::done)
      throw std::runtime_error("the specimen's run " + run.name + " failed: " + marker.reason);
    const auto series = dem::read_result_series(run_dir / "results.h5");
    const double s3 = plan.axes.front().values[run.values.front()].si;
    const double end = series.back().axial_strain;
    for (std::size_t k = 1; k <= o.points; ++k) {
      const double e = end * static_cast<double>(k) / static_cast<double>(o.points);
      const double q = campaign::series_at(series, e, false) + o.noise_q * normal(engine);
      const double ev = campaign::series_at(series, e, true) + o.noise_volumetric * normal(engine);
      fmt::print(csv, "{:.10g},{:.10g},{:.10g},{:.10g}\n", s3 / 1e3, e, q / 1e3, ev);
    }
  }
  write_file_atomically(o.out, [&](std::ostream& s) { s << csv.str(); });
  nlohmann::json truth{{"seed", o.seed},
                       {"set", o.set},
                       {"effects", o.effects},
                       {"noise_q_Pa", o.noise_q},
                       {"noise_volumetric_strain", o.noise_volumetric},
                       {"points_per_curve", o.points},
                       {"campaign", config.string()}};
  write_file_atomically(o.out.string() + ".truth.json", [&](std::ostream& s) { s << truth.dump(2) << "\n"; });
  report << "wrote " << o.out.string() << ": " << plan.runs.size() << " curves of " << o.points
         << " points from specimen seed " << o.seed << " (" << o.out.string()
         << ".truth.json: what is hidden)\n";
}

}  // namespace bondlab::specimen
