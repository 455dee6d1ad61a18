#include "pointguard/app/command.h"

#include <algorithm>
#include <stdexcept>

namespace pointguard::app {
namespace {
std::vector<CommandSpec>& Registry() {
  static std::vector<CommandSpec> registry;  // function-local: safe across static initialisers
  return registry;
}
}  // namespace

bool RegisterCommand(std::string name, std::string summary, CommandSetup setup) {
  auto& registry = Registry();
  const auto same_name = [&](const CommandSpec& spec) { return spec.name == name; };
  if (std::any_of(registry.begin(), registry.end(), same_name)) {
    throw std::logic_error("pointguard: subcommand '" + name + "' registered twice");
  }
  registry.push_back({std::move(name), std::move(summary), std::move(setup)});
  std::sort(registry.begin(), registry.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.name < b.name; });
  return true;
}

const std::vector<CommandSpec>& RegisteredCommands() { return Registry(); }

}  // namespace pointguard::app
