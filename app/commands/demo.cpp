// `pointguard demo`: the paper's experiment 6 closed loop on the embedded default (see
// app/pipeline/demo.h): rendered head cameras, two tags on counter-clockwise arcs, occlusion
// avoidance on, DDS on loopback, everything written to --out.
#include <array>
#include <iostream>
#include <memory>

#include "pointguard/app/command.h"
#include "pointguard/app/pipeline/demo.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

namespace app = pointguard::app;

const bool kDemoRegistered = app::RegisterCommand(
    "demo", "the paper's interactive pointing experiment, vision in the loop, outputs in ./out",
    [](CLI::App& cmd) -> app::CommandRunner {
      auto options = std::make_shared<app::DemoOptions>();
      auto skip = std::make_shared<std::array<bool, 3>>();  // no dds, no compare, no replay check
      cmd.add_option("--out", options->out, "output directory")->capture_default_str();
      cmd.add_option("--duration", options->duration_s, "simulated seconds per run")
          ->capture_default_str()
          ->check(pointguard::app::Seconds(3600.0));
      cmd.add_flag("--no-dds", (*skip)[0], "do not publish on DDS (default: loopback only)");
      cmd.add_flag("--no-compare", (*skip)[1], "skip the comparison run without occlusion avoidance");
      cmd.add_flag("--no-replay-check", (*skip)[2], "skip the bit-for-bit replay check of the main run");
      return [options, skip] {
        options->dds = !(*skip)[0];
        options->compare = !(*skip)[1];
        options->check_replay = !(*skip)[2];
        const app::ScopedStopHandlers stop_handlers;
        return app::RunClosedLoopDemo(*options, std::cout);
      };
    });

}  // namespace
