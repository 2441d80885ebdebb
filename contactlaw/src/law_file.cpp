#include "bondlab/contactlaw/law_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <toml.hpp>
#include <utility>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/common/utf8.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::contactlaw {
namespace {

constexpr std::string_view kFormat = "bondlab-law/1";

SourceLocation where(const toml::value& value, const std::string& source) {
  const auto location = value.location();
  return {source, location.line(), location.column()};
}

units::Dimension dimension_of(std::string_view parameter) {
  const auto unit = parameter_unit(parameter);
  if (unit == "N/m") return units::Dimension::stiffness;
  if (unit == "N") return units::Dimension::force;
  return units::Dimension::dimensionless;
}

// "R_tb_kN" -> ("R_tb", 1e3). nullopt when the key names no parameter with a valid unit.
std::optional<std::pair<std::string_view, double>> split_key(std::string_view key) {
  for (const auto name : kParameterNames) {
    const auto dimension = dimension_of(name);
    if (dimension == units::Dimension::dimensionless) {
      if (key == name) return std::pair{name, 1.0};
      continue;
    }
    if (key.size() > name.size() + 1 && key.starts_with(name) && key[name.size()] == '_') {
      if (const auto scale = units::scale_to_si(key.substr(name.size() + 1), dimension)) {
        return std::pair{name, *scale};
      }
    }
  }
  return std::nullopt;
}

double number(const toml::value& value, const std::string& source, const std::string& what) {
  if (value.is_floating()) return value.as_floating();
  if (value.is_integer()) {
    // toml11 saturates an integer that does not fit in 64 bits (99999999999999999999) instead of
    // failing: a saturated value is refused, not taken as 9.22e18.
    const auto integer = value.as_integer();
    if (integer == std::numeric_limits<std::int64_t>::max() ||
        integer == std::numeric_limits<std::int64_t>::min()) {
      throw InputError(where(value, source),
                       what + ": integer out of range (write large values as floats, e.g. 1e20)");
    }
    return static_cast<double>(integer);
  }
  throw InputError(where(value, source), what + ": expected a number");
}

std::string text_of(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Physical ranges of a bonded contact's parameters (SI, per contact), beyond which a value is a
// typing or unit error: the paper's rods have k ~ 1e8 N/m and strengths of kN. A tiny but non-zero
// R_tb is refused too: the envelope (1 + m F_n/R_tb)^n then gives absurd shear peaks (R_tb = 1e-300
// gave 1.1e69 N).
std::optional<std::string> implausible(std::string_view name, double value) {
  constexpr double kMaxStiffness = 1e13;        // [N/m]
  constexpr double kMaxStrength = 1e9;          // [N]
  constexpr double kMinTensileStrength = 1e-3;  // [N], when bonded
  const auto outside = [&](double low, double high, const std::string& unit) -> std::optional<std::string> {
    if (std::isfinite(value) && value >= low && value <= high) return std::nullopt;
    return std::string(name) + " = " + text_of(value) + " is outside its plausible range [" + text_of(low) +
           ", " + text_of(high) + "]" + (unit.empty() ? "" : " " + unit);
  };
  if (name.starts_with("k_")) return outside(1e-3, kMaxStiffness, "N/m");
  if (name == "R_tb") {
    if (value == 0.0) return std::nullopt;
    if (auto problem = outside(kMinTensileStrength, kMaxStrength, "N"))
      return *problem + " (0 means no bond)";
    return std::nullopt;
  }
  if (name == "R_cb" && value == std::numeric_limits<double>::infinity()) return std::nullopt;
  if (name == "R_cb") return outside(kMinTensileStrength, kMaxStrength, "N (or inf: never crushed)");
  if (name == "R_s0") return outside(0.0, kMaxStrength, "N");
  if (name == "m") return outside(0.0, 1e3, "");
  if (name == "n") {  // check() names the range [0, 1]; only NaN slips past its comparisons
    return std::isnan(value) ? std::optional<std::string>("n = nan is not a number") : std::nullopt;
  }
  if (name == "mu") return outside(0.0, 10.0, "");
  return std::nullopt;
}

std::string string_value(const toml::value& value, const std::string& source, const std::string& what) {
  if (!value.is_string()) throw InputError(where(value, source), what + ": expected a string");
  return value.as_string().str;
}

// One [effects.NAME] table: each parameter by its declared name, a choice by its name, every value
// within its bounds and the set as the effect checks it, each error at its key's file:line:column.
void read_effect(LawFile& law, const std::string& effect, const toml::value& settings,
                 const std::string& source) {
  if (!settings.is_table())
    throw InputError(where(settings, source), "effects." + effect + ": expected a table");
  const Effect* declared = EffectRegistry::instance().find(effect);
  if (declared == nullptr) {
    throw InputError(where(settings, source),
                     "unknown effect '" + effect + "'; known effects: " + EffectRegistry::instance().names());
  }
  const auto& parameters = declared->parameters();
  std::vector<double> values;
  for (const auto& parameter : parameters) values.push_back(parameter.zero);
  auto& target = law.effects[effect];
  for (const auto& [name, parameter_value] : settings.as_table()) {
    const std::string key = "effects." + effect + "." + name;
    std::size_t i = 0;
    while (i < parameters.size() && parameters[i].name != name) ++i;
    if (i == parameters.size()) {
      std::string known;
      for (const auto& parameter : parameters) known += (known.empty() ? "" : ", ") + parameter.name;
      throw InputError(where(parameter_value, source),
                       key + ": no such parameter (" + effect + " has " + known + ")");
    }
    const auto& declaration = parameters[i];
    double v = 0.0;
    if (!declaration.choices.empty() && parameter_value.is_string()) {
      const std::string choice = parameter_value.as_string().str;
      std::size_t c = 0;
      while (c < declaration.choices.size() && declaration.choices[c] != choice) ++c;
      std::string options;
      for (const auto& option : declaration.choices)
        options += (options.empty() ? "\"" : ", \"") + option + "\"";
      if (c == declaration.choices.size())
        throw InputError(where(parameter_value, source), key + ": expected one of " + options);
      v = static_cast<double>(c);
    } else {
      v = number(parameter_value, source, key);
      if (!std::isfinite(v))
        throw InputError(where(parameter_value, source), key + ": expected a finite number");
    }
    if (!(v >= declaration.lower && v <= declaration.upper)) {
      std::ostringstream text;
      text << key << " = " << v << " lies outside its bounds [" << declaration.lower << ", "
           << declaration.upper << "]" << (declaration.unit.empty() ? "" : " ") << declaration.unit;
      throw InputError(where(parameter_value, source), text.str());
    }
    values[i] = v;
    target[name] = v;
  }
  if (const auto problem = declared->check(EffectValues(values)); !problem.empty())
    throw InputError(where(settings, source), "effects." + effect + ": " + problem);
}

LawFile from_toml(const toml::value& root, const std::string& source) {
  if (!root.is_table()) throw InputError({source, 1, 1}, "expected a TOML table");
  LawFile law;
  bool have_format = false;
  bool have_parameters = false;
  for (const auto& [key, value] : root.as_table()) {
    if (key == "format") {
      const auto format = string_value(value, source, "format");
      if (format != kFormat) {
        throw InputError(where(value, source),
                         "format: expected \"" + std::string(kFormat) + "\", found \"" + format + "\"");
      }
      have_format = true;
    } else if (key == "name") {
      law.name = string_value(value, source, "name");
    } else if (key == "description") {
      law.description = string_value(value, source, "description");
    } else if (key == "parameters") {
      if (!value.is_table()) throw InputError(where(value, source), "parameters: expected a table");
      have_parameters = true;
      std::set<std::string_view> seen;
      for (const auto& [parameter_key, parameter_value] : value.as_table()) {
        const auto split = split_key(parameter_key);
        if (!split) {
          throw InputError(where(parameter_value, source),
                           "unknown parameter key '" + parameter_key +
                               "': expected one of k_t, k_c, k_s (suffix _N_per_m, _kN_per_mm, ...), "
                               "R_tb, R_cb, R_s0 (suffix _N or _kN), m, n, mu");
        }
        const auto [name, scale] = *split;
        if (!seen.insert(name).second) {
          throw InputError(where(parameter_value, source), "parameter " + std::string(name) + " given twice");
        }
        const double si = number(parameter_value, source, parameter_key) * scale;
        if (const auto problem = implausible(name, si))
          throw InputError(where(parameter_value, source), *problem);
        set_parameter(law.parameters, name, si);
      }
      for (const auto name : kParameterNames) {
        if (!seen.contains(name)) {
          throw InputError(where(value, source),
                           "[parameters] lacks " + std::string(name) +
                               (parameter_unit(name).empty()
                                    ? ""
                                    : " (with a unit suffix, e.g. " + std::string(name) +
                                          (parameter_unit(name) == "N" ? "_N" : "_N_per_m") + ")"));
        }
      }
      if (const auto problem = check(law.parameters)) throw InputError(where(value, source), *problem);
    } else if (key == "effects") {
      if (!value.is_table()) throw InputError(where(value, source), "effects: expected a table of tables");
      for (const auto& [effect, settings] : value.as_table()) read_effect(law, effect, settings, source);
    } else if (key == "provenance") {
      if (!value.is_table()) throw InputError(where(value, source), "provenance: expected a table");
      for (const auto& [entry, text] : value.as_table()) {
        law.provenance[entry] = text.is_string() ? text.as_string().str : toml::format(text);
      }
    } else {
      throw InputError(where(value, source), "unknown key '" + key +
                                                 "': expected format, name, description, [parameters], "
                                                 "[effects] or [provenance]");
    }
  }
  if (!have_format) throw InputError({source, 1, 1}, "missing format = \"" + std::string(kFormat) + "\"");
  if (!have_parameters) throw InputError({source, 1, 1}, "missing the [parameters] table");
  return law;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          fmt::format_to(std::back_inserter(out), "\\u{:04x}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string toml_float(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::string out = fmt::format("{:.17g}", value);
  // Prefer the shortest text that round-trips exactly.
  for (int digits = 6; digits < 17; ++digits) {
    std::string text = fmt::format("{:.{}g}", value, digits);
    if (std::strtod(text.c_str(), nullptr) == value) {
      out = std::move(text);
      break;
    }
  }
  if (out.find_first_of(".eE") == std::string::npos) out += ".0";
  return out;
}

// A parameter value as a law file writes it: the choice's name for a choice, else a TOML float.
std::string effect_value_text(const Effect* effect, const std::string& parameter, double value) {
  if (effect != nullptr) {
    for (const auto& declaration : effect->parameters()) {
      if (declaration.name != parameter || declaration.choices.empty()) continue;
      const auto index = static_cast<std::size_t>(value);
      if (static_cast<double>(index) == value && index < declaration.choices.size())
        return quoted(declaration.choices[index]);
    }
  }
  return toml_float(value);
}

std::string bare_or_quoted_key(const std::string& key) {
  const bool bare = !key.empty() && key.find_first_not_of(
                                        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                        "0123456789_-") == std::string::npos;
  return bare ? key : quoted(key);
}

}  // namespace

std::optional<std::string> implausible_parameters(const BondParameters& p) {
  for (const auto name : kParameterNames) {
    if (auto problem = implausible(name, get_parameter(p, name))) return problem;
  }
  return std::nullopt;
}

LawFile parse_law(const std::string& text, const std::string& source_name) {
  if (const auto bad = first_invalid_utf8(text)) {
    throw InputError({source_name, bad->line, bad->column},
                     "not valid UTF-8 (a TOML file must be UTF-8 text)");
  }
  std::istringstream stream(text);
  toml::value root;
  try {
    root = toml::parse(stream, source_name);
  } catch (const toml::syntax_error& error) {
    const auto location = error.location();
    throw InputError({source_name, location.line(), location.column()}, "TOML syntax error");
  }
  try {
    return from_toml(root, source_name);
  } catch (const toml::exception& error) {
    const auto location = error.location();
    throw InputError({source_name, location.line(), location.column()}, "invalid law file");
  }
}

LawFile read_law_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path.string(), 0, 0}, "cannot open the law file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_law(buffer.str(), path.string());
}

std::string format_law(const LawFile& law) {
  std::ostringstream out;
  out << "# bondlab bond law. Units are part of each key (suffix _N, _N_per_m; none = dimensionless).\n";
  out << "format = " << quoted(std::string(kFormat)) << "\n";
  out << "name = " << quoted(law.name) << "\n";
  if (!law.description.empty()) out << "description = " << quoted(law.description) << "\n";
  out << "\n[parameters]\n";
  const auto& p = law.parameters;
  out << "k_t_N_per_m = " << toml_float(p.k_t) << "   # normal stiffness in tension\n";
  out << "k_c_N_per_m = " << toml_float(p.k_c) << "   # normal stiffness in compression\n";
  out << "k_s_N_per_m = " << toml_float(p.k_s) << "   # shear stiffness\n";
  out << "R_tb_N = " << toml_float(p.R_tb) << "   # tensile strength (0: no bond)\n";
  out << "R_cb_N = " << toml_float(p.R_cb) << "   # crushing strength (inf: never crushed)\n";
  out << "R_s0_N = " << toml_float(p.R_s0) << "   # peak shear strength at F_n = 0\n";
  out << "m = " << toml_float(p.m) << "   # Eq. 1: R_sb = R_s0 (1 + m F_n / R_tb)^n\n";
  out << "n = " << toml_float(p.n) << "\n";
  out << "mu = " << toml_float(p.mu) << "   # Coulomb friction of residual and broken contacts\n";
  for (const auto& [effect, settings] : law.effects) {
    out << "\n[effects." << bare_or_quoted_key(effect) << "]\n";
    const Effect* declared = EffectRegistry::instance().find(effect);
    for (const auto& [parameter, value] : settings) {
      out << bare_or_quoted_key(parameter) << " = " << effect_value_text(declared, parameter, value) << "\n";
    }
  }
  if (!law.provenance.empty()) {
    out << "\n[provenance]\n";
    for (const auto& [key, value] : law.provenance)
      out << bare_or_quoted_key(key) << " = " << quoted(value) << "\n";
  }
  return out.str();
}

void write_law_file(const std::filesystem::path& path, const LawFile& law) {
  validate(law.parameters);
  const std::string text = format_law(law);
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

namespace {
LawFile resolve_law_unchecked(const std::string& name_or_path, std::optional<double> R_tb) {
  if (name_or_path == "paper-rod") {
    LawFile law{"paper-rod", "Eq. 1 with the rod-test values of Section 2", paper_rod(), {}, {}};
    if (R_tb) {
      law.parameters.R_tb = *R_tb;
      validate(law.parameters);
    }
    return law;
  }
  if (name_or_path == "paper-dem") {
    if (!R_tb)
      throw InputError("law paper-dem needs the bond strength: add --rtb (0, 1kN or 2kN in the paper)");
    LawFile law{"paper-dem", "Table 1 stiffnesses with the Eq. 2 envelope", paper_dem(*R_tb), {}, {}};
    validate(law.parameters);
    return law;
  }
  auto law = read_law_file(name_or_path);
  if (R_tb) {
    law.parameters.R_tb = *R_tb;
    validate(law.parameters);
  }
  return law;
}

}  // namespace

LawFile resolve_law(const std::string& name_or_path, std::optional<double> R_tb) {
  auto law = resolve_law_unchecked(name_or_path, R_tb);
  // --rtb replaces a value the file or preset had: it is held to the same ranges (R_tb = 1e-300 N
  // would make the envelope's peaks absurd).
  if (const auto problem = implausible_parameters(law.parameters)) {
    throw InputError({R_tb ? "--rtb" : name_or_path, 0, 0}, *problem);
  }
  return law;
}

std::optional<std::string> implausible_parameter(std::string_view name, double value) {
  return implausible(name, value);
}

}  // namespace bondlab::contactlaw
