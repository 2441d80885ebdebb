#include "bondlab/campaign/plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml.hpp>

#include "bondlab/common/csv_table.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/parameters.hpp"
#include "bondlab/dem/config.hpp"
#include "bondlab/dem/sample_file.hpp"

namespace bondlab::campaign {
namespace {

using units::Dimension;

struct Source {
  std::string name;
  [[nodiscard]] SourceLocation at(const toml::value& v) const {
    const auto l = v.location();
    return {name, l.line(), l.column()};
  }
};

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError({file.string(), 0, 0}, "cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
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

void only_keys(const toml::value& table, const std::set<std::string>& allowed, const std::string& where,
               const Source& src) {
  if (!table.is_table()) throw InputError(src.at(table), where + " must be a table");
  for (const auto& [key, value] : table.as_table()) {
    if (allowed.count(key) == 0) {
      std::string known;
      for (const auto& k : allowed) known += " " + k;
      throw InputError(src.at(value), "unknown key '" + key + "' in " + where + "; known:" + known);
    }
  }
}

std::string as_string(const toml::value& v, const std::string& what, const Source& src) {
  if (!v.is_string()) throw InputError(src.at(v), what + ": expected a string");
  return v.as_string().str;
}

std::vector<std::string> string_array(const toml::value& v, const std::string& what, const Source& src) {
  if (!v.is_array()) throw InputError(src.at(v), what + ": expected an array of strings");
  std::vector<std::string> out;
  for (const auto& item : v.as_array()) out.push_back(as_string(item, what, src));
  return out;
}

// A value written as a number or a quantity string, as text for --set and run names.
std::string value_text(const toml::value& v, const std::string& what, const Source& src) {
  if (v.is_string()) return v.as_string().str;
  if (v.is_integer()) return std::to_string(v.as_integer());
  if (v.is_floating()) return fmt::format("{:.10g}", v.as_floating());
  throw InputError(src.at(v), what + ": expected a number or a quantity string such as \"100kPa\"");
}

std::filesystem::path relative_to(const std::filesystem::path& base, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : base / p;
}

std::string normalised_key(const std::string& key) { return key == "sigma3" ? "biaxial.sigma3" : key; }

// The SI value of `key` after `key=text` is applied (read back from the configuration's TOML).
double config_si(const std::string& key_as_given, const std::string& text) {
  dem::Config config = dem::default_config();
  dem::apply_override(config, key_as_given + "=" + text);
  const std::string key = dem::without_blanks(key_as_given);  // as apply_override read it
  const auto root = parse_toml(dem::to_toml(config), "configuration");
  const auto dot = key.find('.');
  if (dot == std::string::npos || !root.contains(key.substr(0, dot)) ||
      !toml::find(root, key.substr(0, dot)).contains(key.substr(dot + 1)))
    throw InputError(key_as_given + ": not a key of the configuration written back");
  const auto& value = toml::find(root, key.substr(0, dot), key.substr(dot + 1));
  return value.is_integer() ? static_cast<double>(value.as_integer()) : value.as_floating();
}

// Unit suffix of a column from the unit written in a value ("7.6mm" -> "_m"); "" for bare numbers.
std::string unit_suffix(const std::string& text) {
  if (units::parse_number(text)) return "";
  static const std::vector<std::pair<Dimension, const char*>> suffixes{
      {Dimension::pressure, "_Pa"},
      {Dimension::force, "_N"},
      {Dimension::length, "_m"},
      {Dimension::stiffness, "_N_per_m"},
      {Dimension::time, "_s"},
      {Dimension::strain_rate, "_per_s"},
      {Dimension::density, "_kg_per_m3"},
      {Dimension::velocity, "_m_per_s"},
      {Dimension::angle, "_rad"},
      {Dimension::moment, "_N_m"},
      {Dimension::rotational_stiffness, "_N_m_per_rad"}};
  for (const auto& [dimension, suffix] : suffixes) {
    try {
      (void)units::parse_quantity(text, dimension);
      return suffix;
    } catch (const InputError&) {
    }
  }
  return "";
}

std::string sanitised(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '+' || c == '-';
    out += keep ? c : '_';
  }
  return out;
}

// The value of an effect parameter "effects.NAME.PARAM" as written: a number in SI, or the name of
// one of the parameter's choices (its index). InputError for an unknown effect or parameter.
double effect_value(const std::string& key, const toml::value& v, const Source& src) {
  const auto first = key.find('.'), second = key.find('.', first + 1);
  if (second == std::string::npos || second + 1 >= key.size())
    throw InputError(src.at(v), key + ": expected effects.NAME.PARAMETER");
  const std::string name = key.substr(first + 1, second - first - 1), parameter = key.substr(second + 1);
  const auto* effect = contactlaw::EffectRegistry::instance().find(name);
  if (effect == nullptr)
    throw InputError(src.at(v), key + ": unknown effect '" + name +
                                    "'; known: " + contactlaw::EffectRegistry::instance().names());
  for (const auto& declared : effect->parameters()) {
    if (declared.name != parameter) continue;
    if (v.is_string()) {
      for (std::size_t c = 0; c < declared.choices.size(); ++c)
        if (declared.choices[c] == v.as_string().str) return static_cast<double>(c);
      throw InputError(src.at(v),
                       key + ": expected a number" +
                           (declared.choices.empty() ? std::string() : " or a choice of the parameter"));
    }
    if (v.is_floating()) return v.as_floating();
    if (v.is_integer()) return static_cast<double>(v.as_integer());
    throw InputError(src.at(v), key + ": expected a number");
  }
  throw InputError(src.at(v), key + ": effect " + name + " has no parameter '" + parameter + "'");
}

// [run].effects = { NAME = { PARAM = value, ... }, ... }.
std::map<std::string, std::map<std::string, double>> effects_table(const toml::value& v, const Source& src) {
  if (!v.is_table()) throw InputError(src.at(v), "run.effects: expected a table of effects");
  std::map<std::string, std::map<std::string, double>> out;
  for (const auto& [name, settings] : v.as_table()) {
    if (!settings.is_table())
      throw InputError(src.at(settings), "run.effects." + name + ": expected a table");
    auto& entry = out[name];
    for (const auto& [parameter, value] : settings.as_table())
      entry[parameter] = effect_value("effects." + name + "." + parameter, value, src);
    if (settings.as_table().empty()) (void)effect_value("effects." + name + ".", settings, src);
  }
  return out;
}

// The SI value of one axis value of `key` (an effect parameter, R_tb or a configuration key).
double axis_value_si(const std::string& key, const std::string& text, const toml::value& v,
                     const Source& src) {
  if (key.rfind("effects.", 0) == 0) return effect_value(key, v, src);
  try {
    return key == "rtb" ? units::parse_quantity(text, Dimension::force) : config_si(key, text);
  } catch (const InputError& error) {
    throw InputError(src.at(v), "axis " + key + ": " + error.message());
  }
}

// [[axis]] name = "candidate", keys = [...], values = [[...], ...]: one value per point, each
// setting every key; the points are numbered (zero-padded) in run names.
Axis parse_points_axis(const toml::value& table, const Source& src) {
  only_keys(table, {"name", "keys", "values"}, "[[axis]] of points", src);
  if (!table.contains("keys") || !table.contains("values"))
    throw InputError(src.at(table), "[[axis]] with a name needs keys and values");
  Axis axis;
  axis.key = axis.label = axis.column = as_string(table.at("name"), "axis name", src);
  const bool word = !axis.key.empty() &&
                    axis.key.find_first_not_of("abcdefghijklmnopqrstuvwxyz_0123456789") == std::string::npos;
  if (!word || axis.key == "rtb" || axis.key == "sigma3")
    throw InputError(src.at(table.at("name")), "axis name '" + axis.key +
                                                   "': expected a word of lower-case letters, digits and _ "
                                                   "other than rtb and sigma3");
  for (const auto& key : string_array(table.at("keys"), "axis keys", src)) {
    const auto normalised = normalised_key(key);
    if (std::find(axis.members.begin(), axis.members.end(), normalised) != axis.members.end())
      throw InputError(src.at(table.at("keys")), "axis " + axis.key + ": key " + key + " twice");
    axis.members.push_back(normalised);
  }
  if (axis.members.empty()) throw InputError(src.at(table.at("keys")), "axis " + axis.key + ": no keys");
  const auto& values = table.at("values");
  if (!values.is_array() || values.as_array().empty())
    throw InputError(src.at(values), "axis " + axis.key + ": values must be a non-empty array of arrays");
  const std::size_t width = std::to_string(values.as_array().size() - 1).size();
  for (const auto& point : values.as_array()) {
    if (!point.is_array() || point.as_array().size() != axis.members.size())
      throw InputError(src.at(point), "axis " + axis.key + ": each value is an array of " +
                                          std::to_string(axis.members.size()) + " values, one per key");
    AxisValue value;
    value.si = static_cast<double>(axis.values.size());
    value.text = std::to_string(axis.values.size());
    value.text.insert(0, width - value.text.size(), '0');
    for (std::size_t k = 0; k < axis.members.size(); ++k) {
      const auto& v = point.as_array()[k];
      value.member_texts.push_back(value_text(v, "axis " + axis.key + " " + axis.members[k], src));
      value.member_si.push_back(axis_value_si(axis.members[k], value.member_texts.back(), v, src));
    }
    axis.values.push_back(std::move(value));
  }
  return axis;
}

Axis parse_axis(const toml::value& table, const Source& src) {
  if (table.is_table() && table.contains("name")) return parse_points_axis(table, src);
  only_keys(table, {"key", "values"}, "[[axis]]", src);
  if (!table.contains("key") || !table.contains("values"))
    throw InputError(src.at(table), "[[axis]] needs key and values");
  Axis axis;
  const auto& key_value = table.at("key");
  axis.key = normalised_key(as_string(key_value, "axis key", src));
  const auto& values = table.at("values");
  if (!values.is_array() || values.as_array().empty())
    throw InputError(src.at(values), "axis " + axis.key + ": values must be a non-empty array");
  for (const auto& v : values.as_array()) {
    AxisValue value;
    value.text = value_text(v, "axis " + axis.key, src);
    if (axis.is_effect()) {
      value.si = effect_value(axis.key, v, src);
      axis.values.push_back(value);
      continue;
    }
    try {
      value.si = axis.is_rtb() ? units::parse_quantity(value.text, Dimension::force)
                               : config_si(axis.key, value.text);
    } catch (const InputError& error) {
      throw InputError(src.at(v), "axis " + axis.key + ": " + error.message());
    }
    axis.values.push_back(value);
  }
  if (axis.is_rtb()) {
    axis.label = "rtb";
    axis.column = "rtb_N";
  } else if (axis.is_sigma3()) {
    axis.label = "sigma3";
    axis.column = "sigma3_Pa";
  } else if (axis.is_effect()) {
    axis.label = axis.key.substr(axis.key.rfind('.') + 1);
    axis.column = axis.key;
  } else {
    axis.label = axis.key.substr(axis.key.find('.') + 1);
    axis.column = axis.key + unit_suffix(axis.values.front().text);
  }
  return axis;
}

}  // namespace

double config_value_si(const std::string& key, const std::string& text) { return config_si(key, text); }

const Axis* Plan::axis(const std::string& key) const {
  for (const auto& a : axes)
    if (a.key == key) return &a;
  return nullptr;
}

std::optional<std::size_t> Plan::axis_index(const std::string& key) const {
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (axes[k].key == key) return k;
  return std::nullopt;
}

namespace {
// The bootstrap laws `calibrate --bootstrap N --out DIR` writes (DIR/bootstrap_laws.csv):
// sample,k_t_N_per_m,...,mu — one law per row, the nine base parameters in kParameterNames order.
std::vector<contactlaw::LawFile> read_bootstrap_laws_csv(const std::filesystem::path& file) {
  namespace cl = bondlab::contactlaw;
  auto table = csv::Table::read_file(file);
  const std::string& name = table.source();
  const auto& header = table.header();
  if (header.size() != cl::kParameterNames.size() + 1 || header[0].name != "sample")
    throw InputError({name, std::max<std::size_t>(table.header_line(), 1), 1},
                     "expected the header of calibrate's bootstrap_laws.csv: sample," +
                         std::string("k_t_N_per_m, ..., mu"));
  std::vector<csv::Column> columns{{"sample", false}};
  for (std::size_t k = 0; k < cl::kParameterNames.size(); ++k) {
    const auto& column = header[k + 1];
    if (column.name.rfind(cl::kParameterNames[k], 0) != 0)
      throw InputError(table.header_at(column), "expected column " + std::string(cl::kParameterNames[k]) +
                                                    ", got '" + column.name + "'");
    columns.push_back({column.name, false});
  }
  table.select(columns);
  std::vector<cl::LawFile> laws;
  csv::Row row;
  while (table.next(row)) {
    const std::string sample(row[0]);
    cl::LawFile law{"bootstrap-" + sample, "bootstrap law sample " + sample + " of " + name, {}, {}, {}};
    for (std::size_t k = 0; k < cl::kParameterNames.size(); ++k) {
      const auto value = units::parse_number(row[k + 1]);
      if (!value) row.fail(k + 1, "expected a number, got '" + std::string(row[k + 1]) + "'");
      cl::set_parameter(law.parameters, cl::kParameterNames[k], *value);
    }
    try {
      cl::validate(law.parameters);
    } catch (const std::invalid_argument& error) {
      throw InputError({name, row.line(), 1}, error.what());
    }
    laws.push_back(std::move(law));
  }
  if (laws.empty()) throw InputError({name, 1, 1}, "no law samples");
  return laws;
}
// What one axis value sets in a run: R_tb, an effect parameter or a configuration override.
void set_axis_value(RunSpec& run, const std::string& key, const std::string& text, double si) {
  if (key == "rtb") {
    run.R_tb = si;
  } else if (key.rfind("effects.", 0) == 0) {
    const auto second = key.find('.', 8);
    run.effects[key.substr(8, second - 8)][key.substr(second + 1)] = si;
  } else {
    run.overrides.push_back(key + "=" + text);
  }
}
}  // namespace

std::vector<contactlaw::LawFile> read_law_samples(const std::filesystem::path& file) {
  if (file.extension() == ".csv") return read_bootstrap_laws_csv(file);
  const Source src{file.string()};
  const auto root = parse_toml(read_text(file), src.name);
  only_keys(root, {"format", "description", "law", "provenance"}, "the law-samples file", src);
  if (!root.contains("format") || as_string(root.at("format"), "format", src) != kLawSamplesFormat)
    throw InputError({src.name, 1, 1}, std::string("expected format = \"") + kLawSamplesFormat + "\"");
  if (!root.contains("law") || !root.at("law").is_array() || root.at("law").as_array().empty())
    throw InputError({src.name, 1, 1}, "expected one or more [[law]] tables");
  std::vector<contactlaw::LawFile> laws;
  for (const auto& table : root.at("law").as_array()) {
    // Each [[law]] is a law file without its format line: parse it with the law-file reader.
    toml::value law = table;
    law.as_table()["format"] = "bondlab-law/1";
    std::ostringstream text;
    text << law;
    const auto at = src.at(table);
    laws.push_back(
        contactlaw::parse_law(text.str(), src.name + " ([[law]] at line " + std::to_string(at.line) + ")"));
  }
  return laws;
}

namespace {

// [sample]: a sample file, or a configuration with its overrides and seeds.
void read_sample_section(Plan& plan, const toml::value& root, const std::filesystem::path& base,
                         const std::vector<std::string>& cli_set, const Source& src) {
  if (!root.contains("sample"))
    throw InputError({src.name, 1, 1}, "missing [sample] (file, or config + seeds)");
  const auto& sample = root.at("sample");
  only_keys(sample, {"file", "config", "set", "seeds"}, "[sample]", src);
  if (sample.contains("file")) {
    if (sample.contains("config") || sample.contains("seeds") || sample.contains("set"))
      throw InputError(src.at(sample.at("file")), "[sample]: give either file or config/set/seeds, not both");
    plan.sample_file = relative_to(base, as_string(sample.at("file"), "sample.file", src));
    if (!std::filesystem::exists(plan.sample_file))
      throw InputError(src.at(sample.at("file")),
                       "sample file " + plan.sample_file.string() + " does not exist");
    plan.seeds.push_back(dem::read_sample(plan.sample_file).config.seed);  // recorded in campaign.csv
    return;
  }
  if (sample.contains("config")) {
    plan.sample_config = relative_to(base, as_string(sample.at("config"), "sample.config", src));
    if (!std::filesystem::exists(plan.sample_config))
      throw InputError(src.at(sample.at("config")),
                       "configuration " + plan.sample_config.string() + " does not exist");
  }
  if (sample.contains("set")) plan.sample_set = string_array(sample.at("set"), "sample.set", src);
  if (sample.contains("seeds")) {
    const auto& seeds = sample.at("seeds");
    if (!seeds.is_array() || seeds.as_array().empty())
      throw InputError(src.at(seeds), "sample.seeds: expected a non-empty array of integers");
    for (const auto& s : seeds.as_array()) {
      if (!s.is_integer() || s.as_integer() < 0)
        throw InputError(src.at(s), "sample.seeds: expected non-negative integers");
      const auto seed = static_cast<std::uint64_t>(s.as_integer());
      for (const auto other : plan.seeds)
        if (other == seed)
          throw InputError(src.at(s), "sample.seeds: seed " + std::to_string(seed) + " twice");
      plan.seeds.push_back(seed);
    }
  } else {
    std::vector<std::string> all = plan.sample_set;
    for (const auto& assignment : cli_set)
      if (assignment.rfind("biaxial.", 0) != 0) all.push_back(assignment);
    plan.seeds.push_back(dem::load_config(plan.sample_config, all).seed);
  }
}

// [run]: the settings every run shares.
void read_run_section(Plan& plan, const toml::value& run, const std::filesystem::path& base,
                      const Source& src) {
  only_keys(run, {"config", "set", "rtb", "threads", "effects"}, "[run]", src);
  if (run.contains("effects")) plan.run_effects = effects_table(run.at("effects"), src);
  if (run.contains("config")) {
    plan.run_config = relative_to(base, as_string(run.at("config"), "run.config", src));
    if (!std::filesystem::exists(plan.run_config))
      throw InputError(src.at(run.at("config")),
                       "configuration " + plan.run_config.string() + " does not exist");
  }
  if (run.contains("set")) plan.run_set = string_array(run.at("set"), "run.set", src);
  if (run.contains("rtb")) {
    try {
      plan.run_rtb = units::parse_quantity(value_text(run.at("rtb"), "run.rtb", src), Dimension::force);
    } catch (const InputError& error) {
      throw InputError(src.at(run.at("rtb")), "run.rtb: " + error.message());
    }
  }
  if (run.contains("threads")) {
    const auto& t = run.at("threads");
    if (!t.is_integer() || t.as_integer() < 1)
      throw InputError(src.at(t), "run.threads: expected a positive integer");
    plan.threads_per_run = static_cast<int>(t.as_integer());
  }
}

// [analysis]: how the runs' curves are read.
void read_analysis_section(Plan& plan, const toml::value& analysis, const Source& src) {
  only_keys(analysis, {"residual_strain_window"}, "[analysis]", src);
  if (analysis.contains("residual_strain_window")) {
    const auto& w = analysis.at("residual_strain_window");
    if (!(w.is_floating() || w.is_integer()))
      throw InputError(src.at(w), "analysis.residual_strain_window: expected a number");
    plan.residual_window = w.is_floating() ? w.as_floating() : static_cast<double>(w.as_integer());
    if (!(plan.residual_window > 0.0))
      throw InputError(src.at(w), "analysis.residual_strain_window must be positive");
  }
}

// [[axis]] tables; no key may be set by two axes.
void read_axes(Plan& plan, const toml::value& axes, const Source& src) {
  if (!axes.is_array()) throw InputError(src.at(axes), "axes are written as [[axis]] tables");
  for (const auto& table : axes.as_array()) {
    auto axis = parse_axis(table, src);
    if (plan.axis(axis.key)) throw InputError(src.at(table), "axis " + axis.key + " given twice");
    for (const auto& key : axis.is_points() ? axis.members : std::vector<std::string>{axis.key})
      for (const auto& other : plan.axes)
        if (other.key == key ||
            std::find(other.members.begin(), other.members.end(), key) != other.members.end())
          throw InputError(src.at(table), "key " + key + " is set by two axes");
    plan.axes.push_back(std::move(axis));
  }
}

// One `axis = value` of an override's `when`: the axis and the index of its value.
std::pair<std::size_t, std::size_t> override_condition(const Plan& plan, const std::string& key,
                                                       const toml::value& value, const Source& src) {
  const auto axis_index = plan.axis_index(normalised_key(key));
  if (!axis_index) throw InputError(src.at(value), "override.when: '" + key + "' is not an axis");
  const auto& axis = plan.axes[*axis_index];
  const std::string text = value_text(value, "override.when." + key, src);
  double si = 0.0;
  try {
    si = axis.is_points()   ? static_cast<double>(units::parse_number(text).value_or(-1.0))
         : axis.is_effect() ? effect_value(axis.key, value, src)
         : axis.is_rtb()    ? units::parse_quantity(text, Dimension::force)
                            : config_si(axis.key, text);
  } catch (const InputError& error) {
    throw InputError(src.at(value), "override.when." + key + ": " + error.message());
  }
  std::optional<std::size_t> match;
  for (std::size_t k = 0; k < axis.values.size(); ++k)
    if (std::fabs(axis.values[k].si - si) <= 1e-12 * std::max(1.0, std::fabs(si))) match = k;
  if (!match)
    throw InputError(src.at(value), "override.when." + key + ": " + text + " is not a value of the axis");
  return {*axis_index, *match};
}

// [[override]] tables, read after the axes their conditions name.
void read_overrides(Plan& plan, const toml::value& overrides, const Source& src) {
  if (!overrides.is_array())
    throw InputError(src.at(overrides), "overrides are written as [[override]] tables");
  for (const auto& table : overrides.as_array()) {
    only_keys(table, {"when", "set"}, "[[override]]", src);
    Override o;
    if (!table.contains("set")) throw InputError(src.at(table), "[[override]] needs set = [...]");
    o.set = string_array(table.at("set"), "override.set", src);
    if (table.contains("when")) {
      const auto& when = table.at("when");
      if (!when.is_table())
        throw InputError(src.at(when), "override.when: expected a table { axis = value }");
      for (const auto& [key, value] : when.as_table())
        o.when.push_back(override_condition(plan, key, value, src));
    }
    plan.overrides.push_back(std::move(o));
  }
}

// Every override once, on the defaults, so that a bad key is reported before any run.
void check_overrides(const Plan& plan, const std::vector<std::string>& cli_set) {
  for (const auto& list : {plan.sample_set, plan.run_set, cli_set}) {
    dem::Config check = dem::default_config();
    for (const auto& assignment : list) dem::apply_override(check, assignment);
  }
  for (const auto& o : plan.overrides) {
    dem::Config check = dem::default_config();
    for (const auto& assignment : o.set) dem::apply_override(check, assignment);
  }
}

// One run: its axis values (the combination's digits, last axis fastest), settings and name.
RunSpec make_run(const Plan& plan, std::size_t index, std::size_t seed_index, std::size_t law,
                 std::size_t combination, const std::vector<std::string>& cli_set, const Source& src) {
  RunSpec run;
  run.index = index;
  run.seed_index = seed_index;
  run.seed = plan.seeds.empty() ? 0 : plan.seeds[seed_index];
  if (!plan.law_samples.empty()) run.law_sample = law;
  run.values.resize(plan.axes.size());
  std::size_t rest = combination;
  for (std::size_t a = plan.axes.size(); a-- > 0;) {
    run.values[a] = rest % plan.axes[a].values.size();
    rest /= plan.axes[a].values.size();
  }
  run.overrides = plan.run_set;
  run.R_tb = plan.run_rtb;
  run.effects = plan.run_effects;
  std::string name;
  for (std::size_t a = 0; a < plan.axes.size(); ++a) {
    const auto& axis = plan.axes[a];
    const auto& value = axis.values[run.values[a]];
    if (axis.is_points()) {
      for (std::size_t k = 0; k < axis.members.size(); ++k)
        set_axis_value(run, axis.members[k], value.member_texts[k], value.member_si[k]);
    } else {
      set_axis_value(run, axis.key, value.text, value.si);
    }
    name += (name.empty() ? "" : "_") + axis.label + "-" + sanitised(value.text);
  }
  for (const auto& o : plan.overrides) {
    bool matches = true;
    for (const auto& [a, v] : o.when) matches = matches && run.values[a] == v;
    if (matches) run.overrides.insert(run.overrides.end(), o.set.begin(), o.set.end());
  }
  run.overrides.insert(run.overrides.end(), cli_set.begin(), cli_set.end());
  if (name.empty()) name = "run";
  if (plan.seeds.size() > 1) name += "_seed-" + std::to_string(run.seed);
  if (run.law_sample) name += "_law-" + std::to_string(*run.law_sample);
  run.name = name;
  // Effect values out of their bounds, or a combination the effect refuses, before any run.
  if (!run.effects.empty()) (void)contactlaw::effects_from(run.effects, src.name);
  return run;
}

// The runs: seeds × law samples × the product of the axes (first axis outermost).
void enumerate_runs(Plan& plan, const std::vector<std::string>& cli_set, const Source& src) {
  std::size_t product = 1;
  for (const auto& axis : plan.axes) product *= axis.values.size();
  const std::size_t law_count = std::max<std::size_t>(plan.law_samples.size(), 1);
  std::size_t index = 0;
  for (std::size_t seed_index = 0; seed_index < std::max<std::size_t>(plan.seeds.size(), 1); ++seed_index)
    for (std::size_t law = 0; law < law_count; ++law)
      for (std::size_t combination = 0; combination < product; ++combination)
        plan.runs.push_back(make_run(plan, index++, seed_index, law, combination, cli_set, src));
}

}  // namespace

Plan load_plan(const std::filesystem::path& file, const std::vector<std::string>& cli_set,
               const std::filesystem::path& law_samples) {
  return load_plan_text(file, read_text(file), cli_set, law_samples);
}

Plan load_plan_text(const std::filesystem::path& file, std::string campaign_text,
                    const std::vector<std::string>& cli_set, const std::filesystem::path& law_samples) {
  Plan plan;
  plan.source = file;
  plan.text = std::move(campaign_text);
  const Source src{file.string()};
  const auto root = parse_toml(plan.text, src.name);
  const auto base = file.parent_path();
  only_keys(root, {"format", "name", "description", "sample", "run", "analysis", "axis", "override"},
            "the campaign file", src);
  if (!root.contains("format") || as_string(root.at("format"), "format", src) != kCampaignFormat)
    throw InputError({src.name, 1, 1}, std::string("expected format = \"") + kCampaignFormat + "\"");

  read_sample_section(plan, root, base, cli_set, src);
  if (root.contains("run")) read_run_section(plan, root.at("run"), base, src);
  if (root.contains("analysis")) read_analysis_section(plan, root.at("analysis"), src);
  if (root.contains("axis")) read_axes(plan, root.at("axis"), src);
  if (root.contains("override")) read_overrides(plan, root.at("override"), src);
  if (!law_samples.empty()) {
    plan.law_samples_file = law_samples;
    plan.law_samples = read_law_samples(law_samples);
  }
  const bool rtb_axis = std::any_of(plan.axes.begin(), plan.axes.end(), [](const Axis& a) {
    return a.is_rtb() || std::find(a.members.begin(), a.members.end(), "rtb") != a.members.end();
  });
  if (!rtb_axis && !plan.run_rtb)
    throw InputError({src.name, 1, 1}, "no R_tb: give an axis with key = \"rtb\" or [run] rtb = \"1kN\"");
  check_overrides(plan, cli_set);
  enumerate_runs(plan, cli_set, src);
  return plan;
}

}  // namespace bondlab::campaign
