#include "bondlab/contactlaw/rod_path.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <toml.hpp>

#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/common/utf8.hpp"

namespace bondlab::contactlaw {

std::string_view to_string(Dof dof) {
  switch (dof) {
    case Dof::normal: return "normal";
    case Dof::shear: return "shear";
    case Dof::rotation: return "rotation";
  }
  return "unknown";
}

namespace {

constexpr const char* kPathFormat = "bondlab-path/1";

SourceLocation where(const toml::value& value, const std::string& source) {
  const auto location = value.location();
  return {source, location.line(), location.column()};
}

// A quantity written as a string with its unit ("4kN") or as a bare number in SI.
double quantity(const toml::value& value, units::Dimension dimension, const std::string& key,
                const std::string& source) {
  std::string text;
  if (value.is_string()) {
    text = value.as_string().str;
  } else if (value.is_floating()) {
    // TOML has nan and inf literals: a target or a radius must be a number the driver can reach.
    if (!std::isfinite(value.as_floating()))
      throw InputError(where(value, source), key + ": expected a finite quantity");
    return value.as_floating();
  } else if (value.is_integer()) {
    return static_cast<double>(value.as_integer());
  } else {
    throw InputError(where(value, source), key + ": expected a quantity such as \"4kN\" or a number in SI");
  }
  try {
    const double v = units::parse_quantity(text, dimension);
    if (!std::isfinite(v)) throw InputError(where(value, source), key + ": expected a finite quantity");
    return v;
  } catch (const InputError& error) {
    if (error.where().line > 0) throw;
    throw InputError(where(value, source), key + ": " + error.message());
  }
}

DofControl control(const toml::value& table, Dof dof, const std::string& key, const std::string& source) {
  if (!table.is_table())
    throw InputError(where(table, source),
                     key + ": expected { displacement = \"...\" } or { force = \"...\" }");
  const auto& t = table.as_table();
  if (t.size() != 1 || !(t.count("displacement") || t.count("force"))) {
    throw InputError(
        where(table, source),
        key + ": control one quantity of the degree, displacement or force (a degree left out is held)");
  }
  const bool rotation = dof == Dof::rotation;
  if (t.count("displacement")) {
    return {DofControl::Mode::displacement,
            quantity(t.at("displacement"), rotation ? units::Dimension::angle : units::Dimension::length,
                     key + ".displacement", source)};
  }
  return {DofControl::Mode::force,
          quantity(t.at("force"), rotation ? units::Dimension::moment : units::Dimension::force,
                   key + ".force", source)};
}

PathSegment segment(const toml::value& table, std::size_t index, const std::string& source) {
  const std::string name = "segment[" + std::to_string(index) + "]";
  if (!table.is_table()) throw InputError(where(table, source), name + ": expected a table");
  PathSegment seg;
  seg.line = table.location().line();
  bool has_steps = false;
  for (const auto& [key, value] : table.as_table()) {
    if (key == "steps") {
      if (!value.is_integer() || value.as_integer() < 1 || value.as_integer() > 10'000'000)
        throw InputError(where(value, source), name + ".steps: expected an integer from 1 to 10000000");
      seg.steps = value.as_integer();
      has_steps = true;
      continue;
    }
    const Dof* dof = nullptr;
    for (const auto& d : kDofs)
      if (to_string(d) == key) dof = &d;
    if (dof == nullptr) {
      throw InputError(
          where(value, source),
          name + "." + key + ": unknown degree of freedom (expected steps, normal, shear, rotation)");
    }
    seg[*dof] = control(value, *dof, name + "." + key, source);
  }
  if (!has_steps) throw InputError(where(table, source), name + ": missing steps = N");
  return seg;
}

// The test type a path is written as in the rod CSV, from what it controls, unless given.
TestType inferred_type(const RodPath& path) {
  bool shear = false, rotation = false, opens = false, closes = false;
  for (const auto& seg : path.segments) {
    shear = shear || seg[Dof::shear].mode != DofControl::Mode::hold;
    rotation = rotation || seg[Dof::rotation].mode != DofControl::Mode::hold;
    if (seg[Dof::normal].mode == DofControl::Mode::displacement)
      (seg[Dof::normal].target < 0.0 ? opens : closes) = true;
  }
  if (shear && rotation) return TestType::shear_torsion;
  if (rotation) return TestType::torsion;
  if (shear) return TestType::shear;
  return opens ? TestType::tension : closes ? TestType::compression : TestType::shear;
}

void top_level(RodPath& path, const std::string& key, const toml::value& value, const std::string& source,
               bool& type_given) {
  if (key == "name" && value.is_string()) {
    path.name = value.as_string().str;
  } else if (key == "test_type" && value.is_string()) {
    const auto type = parse_test_type(value.as_string().str);
    if (!type) {
      throw InputError(where(value, source),
                       "test_type: expected tension, compression, shear, torsion or shear_torsion");
    }
    path.type = *type;
    type_given = true;
  } else if (key == "mean_radius") {
    path.mean_radius = quantity(value, units::Dimension::length, key, source);
    if (!(path.mean_radius > 0.0)) throw InputError(where(value, source), "mean_radius must be positive");
  } else if (key == "specimen" && value.is_integer() && value.as_integer() >= 0) {
    path.specimen = static_cast<std::uint64_t>(value.as_integer());
  } else if (key != "format" && key != "description") {
    throw InputError(where(value, source),
                     "unknown or malformed key '" + key +
                         "': expected format, name, description, test_type, mean_radius, "
                         "specimen and [[segment]]s");
  }
}

}  // namespace

RodPath parse_path(const std::string& text, const std::string& source) {
  if (const auto bad = first_invalid_utf8(text)) {
    throw InputError({source, bad->line, bad->column}, "not valid UTF-8 (a TOML file must be UTF-8 text)");
  }
  std::istringstream stream(text);
  toml::value root;
  try {
    root = toml::parse(stream, source);
  } catch (const toml::syntax_error& error) {
    throw InputError({source, error.location().line(), error.location().column()}, "TOML syntax error");
  }
  if (!root.contains("format") || !root.at("format").is_string() ||
      root.at("format").as_string().str != kPathFormat)
    throw InputError({source, 1, 1}, std::string("expected format = \"") + kPathFormat + "\"");
  RodPath path;
  bool type_given = false;
  for (const auto& [key, value] : root.as_table()) {
    if (key == "segment") continue;
    top_level(path, key, value, source, type_given);
  }
  if (!root.contains("segment") || !root.at("segment").is_array() || root.at("segment").as_array().empty())
    throw InputError({source, 1, 1}, "a path needs at least one [[segment]]");
  const auto& segments = root.at("segment").as_array();
  for (std::size_t k = 0; k < segments.size(); ++k) path.segments.push_back(segment(segments[k], k, source));
  if (!type_given) path.type = inferred_type(path);
  return path;
}

RodPath read_path_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError({file.string(), 0, 0}, "cannot open the path file for reading");
  std::stringstream text;
  text << in.rdbuf();
  return parse_path(text.str(), file.string());
}

}  // namespace bondlab::contactlaw
