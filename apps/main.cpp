// bondlab — one command line for the bond contact law, its calibration and the 2D DEM.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <stdexcept>
#include <vector>

#include "bondlab/common/command_line.hpp"
#include "bondlab/common/foreign_exception.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/interrupt.hpp"
#include "command.hpp"

namespace {

using namespace bondlab::app;

// The exit contract (README, "Exit codes"): every exception becomes a message and exit code 2 (bad
// input, named), 1 (a run that failed, with its cause) or 3 (interrupted by a signal, with where it
// stopped and the command that goes on). This is the one place that decides.
int report_exception(const std::string& command, const std::exception_ptr& error) {
  const std::string prefix = "bondlab" + (command.empty() ? std::string() : " " + command);
  try {
    std::rethrow_exception(error);
  } catch (const bondlab::Interrupted& e) {
    if (!e.announced()) std::cerr << e.message(prefix) << "\n";
    return bondlab::kExitInterrupted;
  } catch (const bondlab::InputError& e) {
    std::cerr << prefix << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    // The libraries' argument checks (a configuration value or law parameter out of its range).
    std::cerr << prefix << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << prefix << ": failed: out of memory (the problem is too large for this machine)\n";
    return kExitFailure;
  } catch (const std::length_error& e) {
    std::cerr << prefix << ": failed: a size limit was exceeded (" << e.what()
              << "); the input asks for an impossibly large problem\n";
    return kExitFailure;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << prefix << ": failed: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << prefix << ": failed: " << e.what() << "\n";
    return kExitFailure;
  } catch (...) {
    if (const auto text = bondlab::describe_foreign_exception(error)) {
      std::cerr << prefix << ": failed: " << *text << "\n";
    } else {
      std::cerr << prefix << ": failed: unknown error\n";
    }
    return kExitFailure;
  }
}

// An exception that cannot propagate (thrown inside an OpenMP region or a destructor) ends in
// std::terminate; end with the same message and exit code 1 instead of SIGABRT.
[[noreturn]] void terminate_with_message() {
  const auto error = std::current_exception();
  if (error) {
    (void)report_exception("", error);
  } else {
    std::cerr << "bondlab: failed: internal error (terminate without an exception)\n";
  }
  std::cerr.flush();
  std::_Exit(kExitFailure);
}

int run_main(int argc, char** argv) {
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
    } catch (...) {
      return report_exception(command.app->get_name(), std::current_exception());
    }
  }
  return kExitBadInput;
}

}  // namespace

// A failed run ends without the libraries' exit-time teardown: HDF5 1.10 crashes in H5close() on
// a file whose close failed (a full disk), which would turn exit code 1 into SIGSEGV. Every output
// has been committed or removed by then (RAII during the unwinding), so nothing is lost.
[[noreturn]] void exit_after_failure(int code) {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

int main(int argc, char** argv) {
  std::set_terminate(terminate_with_message);
  bondlab::record_command_line(argc, argv);
  // SIGTERM, SIGINT, SIGHUP: the long loops stop at a step boundary with a checkpoint (exit code 3).
  bondlab::install_interrupt_handlers();
  int code = kExitFailure;
  try {
    code = run_main(argc, argv);
  } catch (...) {
    code = report_exception("", std::current_exception());
  }
  if (code == kExitOk && bondlab::interrupt_requested()) {
    // The command had no step left to stop at: what it was asked for is written completely.
    std::cerr << "bondlab: " << bondlab::signal_name(bondlab::interrupt_signal())
              << " came when the work was done; its outputs are complete\n";
  }
  if (code != kExitOk) exit_after_failure(code);
  return code;
}
