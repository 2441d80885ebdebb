#include "bondlab/common/units.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>

#include "bondlab/common/input_error.hpp"

namespace bondlab::units {
namespace {

struct UnitEntry {
  std::string_view symbol;
  Dimension dimension;
  double scale;  // multiply a value in this unit by scale to get SI
};

constexpr std::array kUnits{
    UnitEntry{"", Dimension::dimensionless, 1.0},
    UnitEntry{"N", Dimension::force, 1.0},
    UnitEntry{"kN", Dimension::force, 1e3},
    UnitEntry{"MN", Dimension::force, 1e6},
    UnitEntry{"m", Dimension::length, 1.0},
    UnitEntry{"mm", Dimension::length, 1e-3},
    UnitEntry{"um", Dimension::length, 1e-6},
    UnitEntry{"µm", Dimension::length, 1e-6},
    UnitEntry{"Pa", Dimension::pressure, 1.0},
    UnitEntry{"kPa", Dimension::pressure, 1e3},
    UnitEntry{"MPa", Dimension::pressure, 1e6},
    UnitEntry{"GPa", Dimension::pressure, 1e9},
    UnitEntry{"N/m", Dimension::stiffness, 1.0},
    UnitEntry{"kN/m", Dimension::stiffness, 1e3},
    UnitEntry{"MN/m", Dimension::stiffness, 1e6},
    UnitEntry{"N/mm", Dimension::stiffness, 1e3},
    UnitEntry{"kN/mm", Dimension::stiffness, 1e6},
    UnitEntry{"N_per_m", Dimension::stiffness, 1.0},
    UnitEntry{"kN_per_m", Dimension::stiffness, 1e3},
    UnitEntry{"MN_per_m", Dimension::stiffness, 1e6},
    UnitEntry{"N_per_mm", Dimension::stiffness, 1e3},
    UnitEntry{"kN_per_mm", Dimension::stiffness, 1e6},
    UnitEntry{"s", Dimension::time, 1.0},
    UnitEntry{"ms", Dimension::time, 1e-3},
    UnitEntry{"min", Dimension::time, 60.0},
    UnitEntry{"h", Dimension::time, 3600.0},
    UnitEntry{"1/s", Dimension::strain_rate, 1.0},
    UnitEntry{"%/s", Dimension::strain_rate, 1e-2},
    UnitEntry{"%/min", Dimension::strain_rate, 1e-2 / 60.0},
    UnitEntry{"rad", Dimension::angle, 1.0},
    UnitEntry{"mrad", Dimension::angle, 1e-3},
    UnitEntry{"deg", Dimension::angle, 3.14159265358979323846 / 180.0},
    UnitEntry{"N*m", Dimension::moment, 1.0},
    UnitEntry{"Nm", Dimension::moment, 1.0},
    UnitEntry{"kN*m", Dimension::moment, 1e3},
    UnitEntry{"kNm", Dimension::moment, 1e3},
    UnitEntry{"N*m/rad", Dimension::rotational_stiffness, 1.0},
    UnitEntry{"Nm/rad", Dimension::rotational_stiffness, 1.0},
    UnitEntry{"m/s", Dimension::velocity, 1.0},
    UnitEntry{"mm/s", Dimension::velocity, 1e-3},
    UnitEntry{"um/s", Dimension::velocity, 1e-6},
    UnitEntry{"kg/m3", Dimension::density, 1.0},
    UnitEntry{"g/cm3", Dimension::density, 1e3},
};

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  return text;
}

}  // namespace

std::string_view name(Dimension dimension) {
  switch (dimension) {
    case Dimension::dimensionless: return "dimensionless number";
    case Dimension::force: return "force";
    case Dimension::length: return "length";
    case Dimension::pressure: return "pressure";
    case Dimension::stiffness: return "stiffness";
    case Dimension::time: return "time";
    case Dimension::strain_rate: return "strain rate";
    case Dimension::density: return "density";
    case Dimension::angle: return "angle";
    case Dimension::moment: return "moment";
    case Dimension::rotational_stiffness: return "rotational stiffness";
    case Dimension::velocity: return "velocity";
  }
  return "quantity";
}

std::optional<double> scale_to_si(std::string_view symbol, Dimension dimension) {
  for (const auto& unit : kUnits) {
    if (unit.dimension == dimension && unit.symbol == symbol) return unit.scale;
  }
  return std::nullopt;
}

std::string accepted_symbols(Dimension dimension) {
  std::string list;
  for (const auto& unit : kUnits) {
    if (unit.dimension != dimension || unit.symbol.empty()) continue;
    if (unit.symbol.find("_per_") != std::string_view::npos || unit.symbol == "µm") continue;
    if (!list.empty()) list += ", ";
    list += unit.symbol;
  }
  return list;
}

std::optional<double> parse_number(std::string_view text) {
  text = trim(text);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto* const end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc{} || ptr != end || std::isnan(value)) return std::nullopt;
  return value;
}

double parse_quantity(std::string_view text, Dimension dimension) {
  const std::string_view trimmed = trim(text);
  // Split at the end of the leading number: digits, sign, point, exponent, "inf".
  std::size_t split = 0;
  while (split < trimmed.size()) {
    const char c = trimmed[split];
    const bool exponent_sign =
        (c == '+' || c == '-') && split > 0 && (trimmed[split - 1] == 'e' || trimmed[split - 1] == 'E');
    const bool exponent = (c == 'e' || c == 'E') && split > 0 && split + 1 < trimmed.size() &&
                          (std::isdigit(static_cast<unsigned char>(trimmed[split + 1])) ||
                           trimmed[split + 1] == '+' || trimmed[split + 1] == '-');
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.' || (split == 0 && (c == '-' || c == '+')) ||
        exponent || exponent_sign) {
      ++split;
    } else {
      break;
    }
  }
  if (trimmed.substr(split).starts_with("inf")) split += 3;
  const std::string_view number_part = trimmed.substr(0, split);
  const std::string_view unit_part = trim(trimmed.substr(split));
  const auto value = parse_number(number_part);
  // A bare number is already in SI.
  const auto scale = unit_part.empty() ? std::optional<double>(1.0) : scale_to_si(unit_part, dimension);
  if (!value || !scale) {
    std::string expected = "expected a " + std::string(name(dimension));
    if (dimension != Dimension::dimensionless) {
      expected += " with a unit (" + accepted_symbols(dimension) + ")";
    }
    throw InputError("'" + std::string(text) + "': " + expected);
  }
  return *value * *scale;
}

}  // namespace bondlab::units
