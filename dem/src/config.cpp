#include "bondlab/dem/config.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <toml.hpp>

#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/common/utf8.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/validate.hpp"

namespace bondlab::dem {
namespace {

using units::Dimension;

enum class Kind { real, integer };

struct Key {
  const char* name;
  Kind kind;
  Dimension dimension;
  std::function<double&(Config&)> real;
  std::function<void(Config&, double)> set_int;
  std::function<double(const Config&)> get_int;
  double int_max = 0.0;  // largest value the integer field holds
};

#define REAL(NAME, FIELD, DIM)                                                                 \
  Key {                                                                                        \
    NAME, Kind::real, DIM, [](Config& c) -> double& { return c.FIELD; }, nullptr, nullptr, 0.0 \
  }
// An integer key's largest value: its field's, and at most int64's (to_toml writes int64).
#define INT(NAME, FIELD)                                                                                 \
  Key {                                                                                                  \
    NAME, Kind::integer, Dimension::dimensionless, nullptr,                                              \
        [](Config& c, double v) { c.FIELD = static_cast<decltype(c.FIELD)>(v); },                        \
        [](const Config& c) { return static_cast<double>(c.FIELD); },                                    \
        static_cast<double>(std::min<std::uint64_t>(std::numeric_limits<decltype(Config::FIELD)>::max(), \
                                                    std::numeric_limits<std::int64_t>::max()))           \
  }

const std::vector<Key>& keys() {
  static const std::vector<Key> table{
      INT("sample.n_discs", n_discs),
      INT("sample.size_classes", size_classes),
      REAL("sample.d_min", d_min, Dimension::length),
      REAL("sample.d_max", d_max, Dimension::length),
      REAL("sample.d50", d50, Dimension::length),
      REAL("sample.C_u", C_u, Dimension::dimensionless),
      REAL("sample.density", density, Dimension::density),
      REAL("sample.width", width, Dimension::length),
      REAL("sample.thickness", thickness, Dimension::length),
      REAL("sample.void_ratio", void_ratio, Dimension::dimensionless),
      INT("sample.seed", seed),
      INT("preparation.layers", layers),
      REAL("preparation.under_compaction", under_compaction, Dimension::dimensionless),
      REAL("preparation.compaction_rate", compaction_rate, Dimension::strain_rate),
      REAL("preparation.pressure", pressure, Dimension::pressure),
      REAL("preparation.bond_gap_tolerance", bond_gap_tolerance, Dimension::dimensionless),
      REAL("preparation.friction", friction, Dimension::dimensionless),
      REAL("preparation.void_ratio_tolerance", void_ratio_tolerance, Dimension::dimensionless),
      INT("preparation.fixed_rotation", fixed_rotation),
      REAL("contact.k_n", k_n, Dimension::stiffness),
      REAL("contact.k_s", k_s, Dimension::stiffness),
      REAL("contact.mu", mu, Dimension::dimensionless),
      REAL("contact.wall_k_n", wall_k_n, Dimension::stiffness),
      REAL("dem.time_step", time_step, Dimension::time),
      REAL("dem.time_step_safety", time_step_safety, Dimension::dimensionless),
      REAL("dem.skin", skin, Dimension::length),
      REAL("dem.local_damping", local_damping, Dimension::dimensionless),
      REAL("dem.contact_damping", contact_damping, Dimension::dimensionless),
      INT("dem.damp_fluctuation", damp_fluctuation),
      INT("dem.threads", threads),
      REAL("equilibrium.unbalanced_force_ratio", unbalanced_force_ratio, Dimension::dimensionless),
      REAL("equilibrium.stress_tolerance", stress_tolerance, Dimension::dimensionless),
      INT("equilibrium.max_steps", max_steps),
      REAL("biaxial.sigma3", sigma3, Dimension::pressure),
      REAL("biaxial.max_axial_strain", max_axial_strain, Dimension::dimensionless),
      REAL("biaxial.inertial_number", inertial_number, Dimension::dimensionless),
      REAL("biaxial.max_inertial_number", max_inertial_number, Dimension::dimensionless),
      REAL("biaxial.max_unbalanced_force_ratio", max_unbalanced_force_ratio, Dimension::dimensionless),
      REAL("biaxial.strain_rate", strain_rate, Dimension::strain_rate),
      REAL("biaxial.servo_alpha", servo_alpha, Dimension::dimensionless),
      REAL("biaxial.servo_integral", servo_integral, Dimension::dimensionless),
      REAL("biaxial.servo_max_speed", servo_max_speed, Dimension::velocity),
      REAL("biaxial.record_every", record_every, Dimension::dimensionless),
      REAL("biaxial.snapshot_every", snapshot_every, Dimension::dimensionless),
      INT("biaxial.checkpoint_every", checkpoint_every),
  };
  return table;
}
#undef REAL
#undef INT

const Key* find_key(const std::string& name) {
  for (const auto& key : keys()) {
    if (name == key.name) return &key;
  }
  return nullptr;
}

std::string unknown_key_message(const std::string& name) {
  std::string message = "unknown configuration key '" + name + "'; known keys:";
  for (const auto& key : keys()) message += std::string(" ") + key.name;
  return message;
}

// Stores `value` (already SI) into the key, checking integers.
void store(Config& config, const Key& key, double value, const SourceLocation& where) {
  if (!std::isfinite(value)) throw InputError(where, std::string(key.name) + ": expected a finite number");
  if (key.kind == Kind::integer) {
    if (value != std::floor(value) || value < 0.0) {
      throw InputError(where, std::string(key.name) + ": expected a non-negative integer");
    }
    // Compared before the conversion: 3e9 discs must not wrap around to a negative int.
    if (!(value < key.int_max + 1.0)) {
      std::ostringstream message;
      message << std::fixed << std::setprecision(0) << key.name << ": " << value << " is too large (at most "
              << key.int_max << ")";
      throw InputError(where, message.str());
    }
    key.set_int(config, value);
  } else {
    key.real(config) = value;
  }
}

double value_from_text(const Key& key, const std::string& text, const SourceLocation& where) {
  if (const auto number = units::parse_number(text)) return *number;
  if (key.dimension == Dimension::dimensionless || key.kind == Kind::integer) {
    throw InputError(where, std::string(key.name) + ": expected a number, got '" + text + "'");
  }
  try {
    return units::parse_quantity(text, key.dimension);
  } catch (const InputError& error) {
    throw InputError(where, std::string(key.name) + ": " + error.message());
  }
}

void apply_table(Config& config, const toml::value& root, const std::string& source) {
  const auto where = [&](const toml::value& v) {
    const auto l = v.location();
    return SourceLocation{source, l.line(), l.column()};
  };
  if (!root.is_table()) throw InputError({source, 1, 1}, "expected a TOML table");
  for (const auto& [section, table] : root.as_table()) {
    if (!table.is_table()) {
      throw InputError(where(table), "'" + section +
                                         "' must be a table ([sample], [preparation], [contact], "
                                         "[dem], [equilibrium], [biaxial])");
    }
    for (const auto& [name, value] : table.as_table()) {
      const std::string full = section + "." + name;
      const Key* key = find_key(full);
      if (key == nullptr) throw InputError(where(value), unknown_key_message(full));
      double si;
      if (value.is_floating())
        si = value.as_floating();
      else if (value.is_integer()) {
        // toml11 saturates integers that do not fit in 64 bits instead of failing.
        const auto integer = value.as_integer();
        if (integer == std::numeric_limits<std::int64_t>::max() ||
            integer == std::numeric_limits<std::int64_t>::min()) {
          throw InputError(where(value), full + ": integer out of range");
        }
        si = static_cast<double>(integer);
      } else if (value.is_string())
        si = value_from_text(*key, value.as_string().str, where(value));
      else
        throw InputError(where(value), full + ": expected a number or a quantity string such as \"7.6mm\"");
      store(config, *key, si, where(value));
    }
  }
}

toml::value parse_toml(const std::string& text, const std::string& source) {
  if (const auto bad = first_invalid_utf8(text)) {
    throw InputError({source, bad->line, bad->column}, "not valid UTF-8 (a TOML file must be UTF-8 text)");
  }
  std::istringstream stream(text);
  try {
    return toml::parse(stream, source);
  } catch (const toml::syntax_error& error) {
    const auto l = error.location();
    throw InputError({source, l.line(), l.column()}, "TOML syntax error");
  }
}

}  // namespace

Config default_config() {
  namespace p = bondlab::paper;
  Config c;
  c.n_discs = p::dem_disc_count;
  c.size_classes = p::dem_size_classes;
  c.d_min = p::dem_d_min;
  c.d_max = p::dem_d_max;
  c.d50 = p::dem_d50;
  c.C_u = p::dem_C_u;
  c.density = p::dem_density;
  c.width = p::dem_sample_width;
  c.thickness = 1.0;
  c.void_ratio = p::dem_planar_void_ratio;
  c.seed = 1;
  c.layers = 5;
  c.under_compaction = 0.1;
  c.compaction_rate = 2.0;
  c.pressure = p::dem_preparation_pressure;
  c.bond_gap_tolerance = 1e-3;
  c.friction = -1.0;
  c.void_ratio_tolerance = 0.0;
  c.fixed_rotation = 0;
  c.k_n = p::dem_k_n;
  c.k_s = p::dem_k_s;
  c.mu = p::dem_mu;
  c.wall_k_n = 0.0;
  c.time_step = 0.0;
  c.time_step_safety = 0.2;
  c.skin = 1.0e-3;
  c.local_damping = 0.7;
  c.contact_damping = 0.0;
  c.damp_fluctuation = 1;
  c.threads = 0;
  c.unbalanced_force_ratio = 1e-3;
  c.stress_tolerance = 0.01;
  c.max_steps = 2'000'000;
  c.sigma3 = p::dem_sigma3_values[1];
  c.max_axial_strain = 0.15;
  c.inertial_number = 5e-5;
  c.max_inertial_number = 1e-3;
  c.max_unbalanced_force_ratio = 0.02;
  c.strain_rate = 0.0;
  c.servo_alpha = 0.5;
  c.servo_integral = 1e-2;
  c.servo_max_speed = 0.1;
  c.record_every = 5e-4;
  c.snapshot_every = 0.01;
  c.checkpoint_every = 20'000;
  return c;
}

std::string without_blanks(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return std::string(text.substr(first, text.find_last_not_of(" \t") - first + 1));
}

void apply_override(Config& config, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw InputError("--set '" + assignment + "': expected section.key=value (e.g. sample.n_discs=800)");
  }
  const std::string name = without_blanks(std::string_view(assignment).substr(0, eq));
  std::string text = without_blanks(std::string_view(assignment).substr(eq + 1));
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') text = text.substr(1, text.size() - 2);
  const Key* key = find_key(name);
  const SourceLocation where{"--set " + name, 0, 0};
  if (key == nullptr) throw InputError(where, unknown_key_message(name));
  store(config, *key, value_from_text(*key, text, where), where);
}

Config parse_config(const std::string& text, const std::string& source_name) {
  Config config = default_config();
  apply_table(config, parse_toml(text, source_name), source_name);
  return config;
}

Config load_config(const Config& base, const std::filesystem::path& path,
                   const std::vector<std::string>& overrides) {
  Config config = base;
  if (!path.empty()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError({path.string(), 0, 0}, "cannot open the configuration file");
    std::stringstream buffer;
    buffer << in.rdbuf();
    apply_table(config, parse_toml(buffer.str(), path.string()), path.string());
  }
  for (const auto& assignment : overrides) apply_override(config, assignment);
  validate_config(config);
  return config;
}

Config load_config(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  return load_config(default_config(), path, overrides);
}

std::string to_toml(const Config& config) {
  std::ostringstream out;
  out << std::setprecision(17);
  std::string section;
  Config copy = config;
  for (const auto& key : keys()) {
    const std::string name = key.name;
    const auto dot = name.find('.');
    if (name.substr(0, dot) != section) {
      section = name.substr(0, dot);
      out << (out.tellp() > 0 ? "\n" : "") << "[" << section << "]\n";
    }
    const double value = key.kind == Kind::integer ? key.get_int(copy) : key.real(copy);
    out << name.substr(dot + 1) << " = ";
    if (key.kind == Kind::integer)
      out << static_cast<std::int64_t>(value);
    else {
      std::ostringstream number;
      number << std::setprecision(17) << value;
      std::string s = number.str();
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
      out << s;
    }
    out << "\n";
  }
  return out.str();
}

std::vector<std::string> config_keys() {
  std::vector<std::string> out;
  for (const auto& key : keys()) out.emplace_back(key.name);
  return out;
}

}  // namespace bondlab::dem

namespace bondlab::dem {

Config test_config(const Config& sample_config) {
  Config out = default_config();
  Config sample = sample_config;
  for (const auto& key : keys()) {
    const std::string name = key.name;
    const std::string section = name.substr(0, name.find('.'));
    if (section != "sample" && section != "preparation" && section != "contact") continue;
    if (key.kind == Kind::integer)
      key.set_int(out, key.get_int(sample));
    else
      key.real(out) = key.real(sample);
  }
  return out;
}

}  // namespace bondlab::dem
