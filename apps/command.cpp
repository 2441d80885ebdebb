#include "bondlab/common/input_error.hpp"
#include "command.hpp"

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
  return app->add_option_function<std::string>(
                name, [&target, dimension](const std::string& text) { target = units::parse_quantity(text, dimension); },
                description)
      ->check(quantity);
}

}  // namespace bondlab::app
