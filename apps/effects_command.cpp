// bondlab effects — the registry of effects that extend the base law.
#include <fmt/printf.h>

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
              for (const auto& segment : effect->acts_on()) {
                std::cout << " " << contactlaw::to_string(segment.test) << "/"
                          << contactlaw::to_string(segment.branch);
              }
              if (effect->uses_rotation()) std::cout << " (acts in rotation: a contact moment)";
              std::cout << "\n";
              for (const auto& p : effect->parameters()) {
                std::string choices;
                for (const auto& c : p.choices) choices += (choices.empty() ? " one of " : ", ") + c;
                std::cout << fmt::sprintf("    %-12s [%s]  bounds [%g, %g]  zero %g  typical %g%s  — %s\n",
                                          p.name, p.unit.empty() ? "-" : p.unit, p.lower, p.upper, p.zero,
                                          p.typical, choices, p.description);
              }
              for (const auto& h : effect->history_variables()) {
                std::cout << fmt::sprintf("    history %-s [%s]  initial %g  — %s\n", h.name,
                                          h.unit.empty() ? "-" : h.unit, h.initial, h.description);
              }
            }
            return kExitOk;
          }};
}

const bool registered = register_command(15, make_effects_command);
}  // namespace

}  // namespace bondlab::app
