#include "bondlab/specimen/free_parameter.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <map>

#include "bondlab/campaign/plan.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"
#include "bondlab/contactlaw/effect.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/dem/config.hpp"

namespace bondlab::specimen {
namespace {

// %.17g: the value read back bit for bit.
std::string exact(double v) {
  std::array<char, 40> text{};
  const auto end =
      std::to_chars(text.data(), text.data() + text.size(), v, std::chars_format::general, 17).ptr;
  return {text.data(), end};
}

// Whether configuration key `key` holds an integer (its TOML value has no fraction).
bool integer_key(const std::string& key) {
  const std::string toml = dem::to_toml(dem::default_config());
  const auto dot = key.find('.');
  const std::string section = "[" + key.substr(0, dot) + "]", name = key.substr(dot + 1) + " = ";
  const auto at = toml.find(section);
  const auto line = toml.find("\n" + name, at);
  if (at == std::string::npos || line == std::string::npos) return false;
  const auto value = toml.substr(line + 1 + name.size(), toml.find('\n', line + 1) - line - 1 - name.size());
  return value.find_first_of(".eE") == std::string::npos &&
         value.find_first_not_of("-0123456789") == std::string::npos;
}

// The SI value of an effect parameter, checked against the effect's declared bounds.
double effect_si(const std::string& key, const std::string& text, const std::string& where) {
  const auto first = key.find('.'), second = key.find('.', first + 1);
  if (second == std::string::npos) throw InputError(where + ": expected effects.NAME.PARAMETER=LO:HI");
  const std::string name = key.substr(first + 1, second - first - 1), parameter = key.substr(second + 1);
  const auto* effect = contactlaw::EffectRegistry::instance().find(name);
  if (effect == nullptr)
    throw InputError(where + ": unknown effect '" + name +
                     "'; known: " + contactlaw::EffectRegistry::instance().names());
  for (const auto& declared : effect->parameters()) {
    if (declared.name != parameter) continue;
    const auto value = units::parse_number(text);
    if (!value) throw InputError(where + ": '" + text + "' is not a number");
    if (!declared.choices.empty())
      throw InputError(where + ": a choice between named options cannot be free; set it in C.toml");
    if (*value < declared.lower || *value > declared.upper)
      throw InputError(where + ": " + text + " is outside the parameter's bounds [" + exact(declared.lower) +
                       ", " + exact(declared.upper) + "]");
    return *value;
  }
  throw InputError(where + ": effect " + name + " has no parameter '" + parameter + "'");
}

double value_si(FreeParameter& p, const std::string& text, const std::string& where) {
  if (p.key == "rtb") {
    p.unit = "N";
    try {
      return units::parse_quantity(text, units::Dimension::force);
    } catch (const InputError& error) {
      throw InputError(where + ": " + error.message());
    }
  }
  if (p.key.rfind("effects.", 0) == 0) return effect_si(p.key, text, where);
  try {
    return campaign::config_value_si(p.key, text);
  } catch (const InputError& error) {
    throw InputError(where + ": " + error.message());
  }
}

}  // namespace

std::string FreeParameter::toml_value(double si) const {
  const double v = settable(si);
  if (key == "rtb") return "\"" + exact(v) + "N\"";
  if (key.rfind("effects.", 0) == 0) {
    std::string text = exact(v);
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // a TOML float
    return text;
  }
  return "\"" + exact(v) + "\"";
}

double FreeParameter::settable(double si) const { return integer ? std::round(si) : si; }

bool FreeParameter::sets_strength() const {
  if (key == "rtb" || key == "contact.mu") return true;
  if (key.rfind("effects.", 0) == 0) return true;  // rolling resistance, scatter, softening, cohesion
  return false;                                    // stiffnesses, damping, numerics
}

namespace {
FreeParameter parameter_key(const std::string& key, const std::string& where) {
  FreeParameter p;
  // The key without surrounding blanks, as the configuration reads it ("contact.mu =0.3:0.7").
  const std::string bare = dem::without_blanks(key);
  p.key = bare == "R_tb" ? "rtb" : bare == "sigma3" ? "biaxial.sigma3" : bare;
  if (p.key.rfind("sample.", 0) == 0 || p.key.rfind("preparation.", 0) == 0)
    throw InputError(where +
                     ": a key of the samples' preparation cannot be free (every candidate runs on "
                     "the same replicate samples); make it part of C.toml's [sample]");
  if (p.key == "biaxial.sigma3")
    throw InputError(where + ": σ3 cannot be free, it comes from the measured curves");
  if (p.key != "rtb" && p.key.rfind("effects.", 0) != 0 && p.key.find('.') == std::string::npos)
    throw InputError(where +
                     ": unknown key; expected rtb, a configuration key (section.key, e.g. "
                     "contact.mu) or effects.NAME.PARAMETER");
  return p;
}
}  // namespace

FreeParameter parse_parameter_value(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos)
    throw InputError("--set " + text + ": expected KEY=VALUE (e.g. rtb=1.5kN)");
  const std::string where = "--set " + text.substr(0, equals);
  auto p = parameter_key(text.substr(0, equals), where);
  p.low = p.high = value_si(p, text.substr(equals + 1), where);
  // "inf" reads as a number; a hidden specimen's parameter must be one a run can hold.
  if (!std::isfinite(p.low))
    throw InputError(where + ": the value must be finite, got '" + text.substr(equals + 1) + "'");
  if (p.key != "rtb" && p.key.rfind("effects.", 0) != 0) p.integer = integer_key(p.key);
  return p;
}

FreeParameter parse_free_parameter(const std::string& text) {
  const auto equals = text.find('=');
  const auto colon = text.find(':', equals == std::string::npos ? 0 : equals);
  if (equals == std::string::npos || colon == std::string::npos)
    throw InputError("--free " + text + ": expected KEY=LO:HI (e.g. rtb=0.5kN:3kN, contact.mu=0.3:0.7)");
  const std::string where = "--free " + text.substr(0, equals);
  auto p = parameter_key(text.substr(0, equals), where);
  const std::string lo = text.substr(equals + 1, colon - equals - 1), hi = text.substr(colon + 1);
  p.low = value_si(p, lo, where);
  p.high = value_si(p, hi, where);
  if (p.key != "rtb" && p.key.rfind("effects.", 0) != 0) p.integer = integer_key(p.key);
  if (!(std::isfinite(p.low) && std::isfinite(p.high)))
    throw InputError(where + ": LO and HI must be finite");
  if (!(p.low < p.high)) throw InputError(where + ": LO (" + lo + ") must be below HI (" + hi + ")");
  if (p.key == "rtb" && p.low < 0.0) throw InputError(where + ": R_tb cannot be negative");
  return p;
}

std::vector<FreeParameter> parse_free_parameters(const std::vector<std::string>& texts) {
  std::vector<FreeParameter> out;
  for (const auto& text : texts) {
    auto p = parse_free_parameter(text);
    for (const auto& other : out)
      if (other.key == p.key) throw InputError("--free " + p.key + ": given twice");
    out.push_back(std::move(p));
  }
  if (out.empty()) throw InputError("--free: give at least one free parameter, KEY=LO:HI");
  return out;
}

}  // namespace bondlab::specimen
