#pragma once
// The pieces every subcommand of `bondlab` shares: how it is registered and how quantities with
// units are read from the command line.

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bondlab/common/units.hpp"

namespace bondlab::app {

// A subcommand: its CLI11 node and what to run when it was chosen (returns the exit code).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// Exit codes shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // a computation failed
inline constexpr int kExitBadInput = 2;  // bad arguments or malformed input files
// 3: interrupted by a signal after writing a checkpoint (bondlab::kExitInterrupted, common/interrupt.hpp)

// Subcommands register themselves from their own source file (apps/<name>_command.cpp), so adding
// a command touches no shared file:
//   const bool registered = register_command(20, make_calibrate_command);
// `order` sorts them in --help.
using CommandFactory = Command (*)(CLI::App& parent);
bool register_command(int order, CommandFactory factory);
std::vector<std::pair<int, CommandFactory>>& command_registry();

// Adds "--name VALUE" where VALUE is a quantity with a unit ("4kN"); parsed into SI.
CLI::Option* add_quantity(CLI::App* app, const std::string& name, std::optional<double>& target,
                          units::Dimension dimension, const std::string& description);

// A number within [low, high] (finite: "nan" and "inf" are refused; CLI::Range lets NaN through).
[[nodiscard]] CLI::Validator finite_range(double low, double high);

// Adds "--effect" settings to a law's effect table: "NAME" switches an effect on at its typical
// values, "NAME.PARAM=VALUE" (VALUE in SI, units allowed) sets one parameter (the others of that
// effect take their typical values). Throws InputError.
void add_effect_settings(std::map<std::string, std::map<std::string, double>>& table,
                         const std::vector<std::string>& settings);

}  // namespace bondlab::app
