// `pointguard replay RUN_DIR --check`: re-runs a recorded run and compares it bit for bit.
#include <iostream>
#include <memory>

#include "pointguard/app/command.h"
#include "pointguard/app/record/replay.h"

namespace {

const bool kReplayRegistered = pointguard::app::RegisterCommand(
    "replay", "re-run a recorded run and compare its log bit for bit", [](CLI::App& cmd) {
      auto opts = std::make_shared<pointguard::app::ReplayOptions>();
      cmd.add_option("run_dir", opts->run_dir, "recorded run directory (log.csv, summary.json)")
          ->required();
      cmd.add_flag("--check", opts->check,
                   "compare the replayed log with the recorded one; exit 1 at the first "
                   "differing tick and field");
      cmd.add_option("--against", opts->against,
                     "compare RUN_DIR/log.csv with this log instead of re-running")
          ->check(CLI::ExistingFile);
      cmd.add_option("--out", opts->out_dir, "where the re-run writes its outputs (default RUN_DIR/replay)");
      return [opts] { return pointguard::app::RunReplay(*opts, std::cout); };
    });

}  // namespace
