#pragma once
// A free parameter of the specimen-level calibration, `--free KEY=LO:HI`: R_tb (`rtb`, a force),
// any configuration key of the biaxial test (`contact.mu`, `dem.local_damping`, ...) or an effect
// parameter of the runs' law (`effects.NAME.PARAM`), with its search interval in SI. The samples'
// own keys (sample.*, preparation.*) and σ3 (from the measured curves) cannot be free: every
// candidate runs on the same replicate samples at the measured confining stresses.

#include <string>
#include <vector>

namespace bondlab::specimen {

struct FreeParameter {
  std::string key;               // "rtb", "contact.mu", "effects.rolling_friction.mu_r"
  double low = 0.0, high = 0.0;  // [SI]
  bool integer = false;          // an integer configuration key (rounded when set)
  std::string unit;              // SI unit for reports ("N", "Pa", "" for dimensionless)

  // The value as a campaign file's axis holds it (a TOML value: a quoted string or a number that
  // reads back to the same double).
  [[nodiscard]] std::string toml_value(double si) const;
  // The value after rounding (integer keys).
  [[nodiscard]] double settable(double si) const;
  // Whether the parameter sets the strength envelope (cohesion or friction), which needs curves at
  // two σ3 or more to be told apart from the other strength parameters.
  [[nodiscard]] bool sets_strength() const;
};

// Parses "KEY=LO:HI" (LO and HI with units where the key has them: "rtb=0.5kN:3kN"). InputError
// naming "--free KEY" for an unknown key, a key that cannot be free, bad numbers or LO >= HI.
[[nodiscard]] FreeParameter parse_free_parameter(const std::string& text);

// Parses "KEY=VALUE" (one of the keys that can be free, at one value): the hidden parameters of a
// synthetic specimen. Returns the parameter (low = high = the value).
[[nodiscard]] FreeParameter parse_parameter_value(const std::string& text);

// Parses every --free; InputError for a key given twice.
[[nodiscard]] std::vector<FreeParameter> parse_free_parameters(const std::vector<std::string>& texts);

}  // namespace bondlab::specimen
