// pointguard: the command-line entry point. Subcommands live in app/commands/, one per file.
#include <cstdio>
#include <exception>
#include <algorithm>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "pointguard/app/command.h"
#include "pointguard/app/runtime/realtime.h"

namespace {

// Levenshtein distance, for "did you mean" on a mistyped command.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// CLI11 reads an unknown first word as a stray argument and says "A subcommand is required".
bool ReportUnknownCommand(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string_view word = argv[1];
  std::string best;
  std::size_t best_distance = 3;  // suggest only near misses
  for (const auto& spec : pointguard::app::RegisteredCommands()) {
    if (spec.name == word) return false;
    const std::size_t d = EditDistance(word, spec.name);
    if (d < best_distance) {
      best_distance = d;
      best = spec.name;
    }
  }
  std::fprintf(stderr, "pointguard: '%s' is not a command%s%s%s; `pointguard --help` lists them\n", argv[1],
               best.empty() ? "" : " (did you mean '", best.c_str(), best.empty() ? "" : "'?)");
  return true;
}

}  // namespace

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

  if (ReportUnknownCommand(argc, argv)) return 2;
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
