#pragma once
// The law file: a complete bond law in TOML, human-editable, units in every key name.
//
//   format = "bondlab-law/1"
//   name = "paper-rod"
//   description = "Eq. 1 with the rod values of Section 2"
//   [parameters]
//   k_t_N_per_m = 8.0e7      # also _kN_per_mm, _MN_per_m, ...
//   k_c_N_per_m = 2.1e8
//   k_s_N_per_m = 6.0e7
//   R_tb_N = 2100.0          # also _kN
//   R_cb_N = inf             # inf: the bond is never crushed
//   R_s0_N = 3500.0
//   m = 1.0
//   n = 0.216
//   mu = 0.2
//   [effects.NAME]           # optional extensions of the law, parameter = value (SI)
//   [provenance]             # optional, free-form strings kept as they are
//
// `bondlab rodtest --law`, `bondlab calibrate` (which writes it) and the DEM share this format.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::contactlaw {

struct LawFile {
  std::string name;
  std::string description;
  BondParameters parameters;
  std::map<std::string, std::map<std::string, double>> effects;  // effect -> parameter -> value
  std::map<std::string, std::string> provenance;
};

// Throws bondlab::InputError (file:line:column) for syntax errors, missing or duplicated
// parameters, unknown keys, wrong units and parameter values that do not make a usable law.
[[nodiscard]] LawFile read_law_file(const std::filesystem::path& path);
[[nodiscard]] LawFile parse_law(const std::string& text, const std::string& source_name);
// The first parameter outside its physical range (stiffness up to 1e13 N/m, strengths up to 1e9 N,
// R_tb 0 or at least 1e-3 N, ...) as a sentence naming it; nullopt when all are plausible. Law
// files are checked with it on reading.
[[nodiscard]] std::optional<std::string> implausible_parameters(const BondParameters& parameters);
// The same for one parameter in SI ("k_t", 1e300), for values given on the command line.
[[nodiscard]] std::optional<std::string> implausible_parameter(std::string_view name, double value);
// Writes atomically; numbers round-trip exactly.
void write_law_file(const std::filesystem::path& path, const LawFile& law);
[[nodiscard]] std::string format_law(const LawFile& law);

// "paper-rod", "paper-dem" (R_tb required) or a path to a law file.
[[nodiscard]] LawFile resolve_law(const std::string& name_or_path, std::optional<double> R_tb);

}  // namespace bondlab::contactlaw
