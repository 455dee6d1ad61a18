#include "pointguard/app/command.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace pointguard::app {
namespace {
std::vector<CommandSpec>& CommandRegistry() {
  static std::vector<CommandSpec> registry;  // function-local: safe across static initialisers
  return registry;
}
}  // namespace

bool RegisterCommand(std::string name, std::string summary, CommandSetup setup) {
  auto& registry = CommandRegistry();
  const auto same_name = [&](const CommandSpec& spec) { return spec.name == name; };
  if (std::any_of(registry.begin(), registry.end(), same_name)) {
    throw std::logic_error("pointguard: subcommand '" + name + "' registered twice");
  }
  registry.push_back({std::move(name), std::move(summary), std::move(setup)});
  std::sort(registry.begin(), registry.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.name < b.name; });
  return true;
}

const std::vector<CommandSpec>& RegisteredCommands() { return CommandRegistry(); }

CLI::Validator Seconds(double max_s) {
  const std::string range = "(0, " + CLI::detail::to_string(max_s) + "]";
  return CLI::Validator(
      [max_s, range](std::string& text) -> std::string {
        double seconds = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), seconds);
        const bool parsed = error == std::errc() && end == text.data() + text.size();
        if (parsed && std::isfinite(seconds) && seconds > 0 && seconds <= max_s) return "";
        return "'" + text + "' is not a number of seconds in " + range;
      },
      "SECONDS");
}

}  // namespace pointguard::app
