// bondlab effects — the registry of effects that extend the base law.
#include <cstdio>
#include <iostream>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "command.hpp"

namespace bondlab::app {
namespace {

Command make_effects_command(CLI::App& parent) {
  auto* app = parent.add_subcommand("effects",
                                    "List the effects that can extend the bond law (for diagnose, "
                                    "calibrate --effects, rodtest --effect)");
  return {app, [] {
            for (const auto* effect : contactlaw::EffectRegistry::instance().all()) {
              std::cout << effect->name() << "\n  " << effect->description() << "\n  acts on:";
              for (const auto& branch : effect->acts_on()) {
                std::cout << " " << contactlaw::to_string(branch.test) << "/" << branch.branch;
              }
              std::cout << "\n";
              for (const auto& p : effect->parameters()) {
                char line[256];
                std::snprintf(line, sizeof line,
                              "    %-12s [%s]  bounds [%g, %g]  zero %g  typical %g  — %s\n", p.name.c_str(),
                              p.unit.empty() ? "-" : p.unit.c_str(), p.lower, p.upper, p.zero, p.typical,
                              p.description.c_str());
                std::cout << line;
              }
            }
            return kExitOk;
          }};
}

const bool registered = register_command(15, make_effects_command);
}  // namespace

}  // namespace bondlab::app
