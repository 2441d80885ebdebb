#pragma once
// Units at the edges. Inside bondlab everything is SI (N, m, Pa, kg, s); values that come from
// users carry their unit explicitly, either written after the number ("4kN", "0.3 mm",
// "100kPa") or as a column/key suffix ("force_kN", "R_tb_N"). This is the one table of units.

#include <optional>
#include <string>
#include <string_view>

namespace bondlab::units {

enum class Dimension {
  dimensionless,
  force,
  length,
  pressure,
  stiffness,
  time,
  strain_rate,
  density,
  angle,                 // rad mrad deg
  moment,                // N*m Nm kN*m kNm
  rotational_stiffness,  // N*m/rad Nm/rad
  velocity,              // m/s mm/s um/s
};

[[nodiscard]] std::string_view name(Dimension dimension);

// Scale to SI for a unit symbol of the given dimension ("kN" -> 1e3), or nullopt if the symbol
// is not a unit of that dimension. Symbols: N kN MN | m mm um µm | Pa kPa MPa GPa |
// N/m kN/m MN/m N/mm kN/mm (also written N_per_m, kN_per_mm, ...) | s ms min h |
// 1/s %/s %/min | kg/m3 g/cm3 | rad mrad deg | N*m Nm kN*m kNm | N*m/rad Nm/rad | m/s mm/s um/s.
[[nodiscard]] std::optional<double> scale_to_si(std::string_view symbol, Dimension dimension);

// The symbols accepted for a dimension, for error messages ("N, kN, MN").
[[nodiscard]] std::string accepted_symbols(Dimension dimension);

// Parses "4kN", "4 kN", "-2.5e3N", "0.3mm". A bare number is taken as already in SI.
// Throws InputError naming the text and the units that would have been accepted.
[[nodiscard]] double parse_quantity(std::string_view text, Dimension dimension);

// Parses a plain floating-point number (the whole text must be consumed; "inf" is accepted,
// "nan" is not). Returns nullopt when the text is not such a number.
[[nodiscard]] std::optional<double> parse_number(std::string_view text);

}  // namespace bondlab::units
