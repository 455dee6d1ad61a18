// pointguard: the command-line entry point. Subcommands live in app/commands/, one per file.
#include <cstdio>
#include <exception>
#include <map>

#include <CLI/CLI.hpp>

#include "pointguard/app/command.h"
#include "pointguard/app/runtime/realtime.h"

int main(int argc, char** argv) {
  using pointguard::app::CommandRunner;
  pointguard::app::ConfigureSteadyStateAllocator();
  CLI::App app{
      "pointguard: a humanoid points at two stereo-tracked targets at 200 Hz without hitting "
      "itself.\nRun `pointguard COMMAND --help` for a command's options."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("pointguard ") + POINTGUARD_VERSION);

  std::map<const CLI::App*, CommandRunner> runners;
  try {
    for (const auto& spec : pointguard::app::RegisteredCommands()) {
      CLI::App* command = app.add_subcommand(spec.name, spec.summary);
      runners[command] = spec.setup(*command);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pointguard: internal error while setting up commands: %s\n", e.what());
    return 70;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // 2: usage error, as most Unix tools
  }

  for (const CLI::App* command : app.get_subcommands()) {
    try {
      return runners.at(command)();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pointguard %s: error: %s\n", command->get_name().c_str(), e.what());
      return 1;
    }
  }
  return 2;
}
