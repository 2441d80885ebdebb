#include "command.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"

namespace bondlab::app {

std::vector<std::pair<int, CommandFactory>>& command_registry() {
  static std::vector<std::pair<int, CommandFactory>> registry;
  return registry;
}

bool register_command(int order, CommandFactory factory) {
  command_registry().emplace_back(order, factory);
  return true;
}

CLI::Option* add_quantity(CLI::App* app, const std::string& name, std::optional<double>& target,
                          units::Dimension dimension, const std::string& description) {
  const CLI::Validator quantity(
      [dimension](std::string& text) -> std::string {
        try {
          (void)units::parse_quantity(text, dimension);
        } catch (const InputError& error) {
          return error.message();
        }
        return {};
      },
      std::string(units::name(dimension)) + " [" + units::accepted_symbols(dimension) + "]", "quantity");
  return app
      ->add_option_function<std::string>(
          name,
          [&target, dimension](const std::string& text) { target = units::parse_quantity(text, dimension); },
          description)
      ->check(quantity);
}

CLI::Validator finite_range(double low, double high) {
  std::ostringstream description;
  description << "finite number in [" << low << ", " << high << "]";
  return CLI::Validator(
      [low, high, text = description.str()](std::string& input) -> std::string {
        const auto value = units::parse_number(input);
        if (!value || !std::isfinite(*value) || *value < low || *value > high) {
          return "'" + input + "': expected a " + text;
        }
        return {};
      },
      description.str(), "finite range");
}

void add_effect_settings(std::map<std::string, std::map<std::string, double>>& table,
                         const std::vector<std::string>& settings) {
  const auto& registry = contactlaw::EffectRegistry::instance();
  for (const auto& setting : settings) {
    const auto dot = setting.find('.');
    const std::string name = setting.substr(0, dot);
    const auto* effect = registry.find(name);
    if (effect == nullptr) {
      throw InputError("--effect " + setting + ": unknown effect '" + name + "'; known: " + registry.names());
    }
    auto& entry = table[name];
    if (dot == std::string::npos) {
      for (const auto& parameter : effect->parameters()) entry.try_emplace(parameter.name, parameter.typical);
      continue;
    }
    const auto equals = setting.find('=', dot);
    if (equals == std::string::npos) throw InputError("--effect " + setting + ": expected NAME.PARAM=VALUE");
    const std::string parameter = setting.substr(dot + 1, equals - dot - 1);
    const auto parameters = effect->parameters();
    const auto it = std::find_if(parameters.begin(), parameters.end(),
                                 [&](const auto& p) { return p.name == parameter; });
    if (it == parameters.end())
      throw InputError("--effect " + setting + ": " + name + " has no parameter '" + parameter + "'");
    const auto dimension = it->unit == "m"   ? units::Dimension::length
                           : it->unit == "N" ? units::Dimension::force
                                             : units::Dimension::dimensionless;
    entry[parameter] = units::parse_quantity(setting.substr(equals + 1), dimension);
    for (const auto& p : parameters) entry.try_emplace(p.name, p.typical);  // the others: typical
  }
}

}  // namespace bondlab::app
