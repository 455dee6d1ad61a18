#pragma once
// Subcommands of the `pointguard` binary register themselves from app/commands/*.cpp:
//
//   const bool kRegistered = pointguard::app::RegisterCommand(
//       "detect", "AprilTag detections as JSON lines", [](CLI::App& cmd) {
//         auto opts = std::make_shared<DetectOptions>();
//         cmd.add_option("images", opts->images, "image files")->required();
//         return [opts] { return RunDetect(*opts); };   // exit code
//       });
//
// A runner returns the process exit code. Set-up and input errors are thrown as exceptions
// whose message names the file, field and value; main() prints them and exits with 1.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace pointguard::app {

using CommandRunner = std::function<int()>;
using CommandSetup = std::function<CommandRunner(CLI::App& command)>;

struct CommandSpec {
  std::string name;
  std::string summary;
  CommandSetup setup;
};

// Adds a subcommand; call it from a namespace-scope initialiser in app/commands/.
bool RegisterCommand(std::string name, std::string summary, CommandSetup setup);

// All registered subcommands, sorted by name.
const std::vector<CommandSpec>& RegisteredCommands();

// A CLI11 check for a duration in seconds: finite, positive and at most `max_s` (a day by
// default), e.g. "--duration: 'nan' is not a number of seconds in (0, 86400]".
CLI::Validator Seconds(double max_s = 86400.0);

}  // namespace pointguard::app
