// bondlab — one command line for the bond contact law, its calibration and the 2D DEM.
#include <algorithm>
#include <iostream>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "command.hpp"

int main(int argc, char** argv) {
  using namespace bondlab::app;
  CLI::App app{"bondlab: bond contact law for cemented granular contacts, rod tests, calibration and 2D DEM"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "bondlab 0.1.0");
  std::vector<Command> commands;
  auto registry = command_registry();
  std::stable_sort(registry.begin(), registry.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& entry : registry) commands.push_back(entry.second(app));

  // CLI11 reports an unknown first word only as "a subcommand is required"; name it instead.
  const auto subcommands = app.get_subcommands({});
  const auto is_command = [&](const std::string& word) {
    return std::any_of(subcommands.begin(), subcommands.end(),
                       [&](const auto* sub) { return sub->get_name() == word; });
  };
  if (argc > 1 && argv[1][0] != '-' && !is_command(argv[1])) {
    std::cerr << "bondlab: unknown command '" << argv[1] << "'; commands:";
    for (const auto* sub : subcommands) std::cerr << " " << sub->get_name();
    std::cerr << "\nRun with --help for more information.\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForVersion& version) {
    return app.exit(version);
  } catch (const CLI::ParseError& error) {
    (void)app.exit(error);  // prints the message and a hint to --help
    return kExitBadInput;
  }
  for (const auto& command : commands) {
    if (!command.app->parsed()) continue;
    try {
      return command.run();
    } catch (const bondlab::InputError& error) {
      std::cerr << "bondlab " << command.app->get_name() << ": error: " << error.what() << "\n";
      return kExitBadInput;
    } catch (const std::invalid_argument& error) {
      std::cerr << "bondlab " << command.app->get_name() << ": error: " << error.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& error) {
      std::cerr << "bondlab " << command.app->get_name() << ": failed: " << error.what() << "\n";
      return kExitFailure;
    }
  }
  return kExitBadInput;
}
