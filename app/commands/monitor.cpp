// `pointguard monitor`: subscribes to the DDS topics and prints their rates and last values.
#include <cstdio>
#include <memory>

#include "pointguard/app/command.h"
#include "pointguard/app/dds/cli_options.h"
#include "pointguard/app/dds/monitor.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

struct MonitorCommandOptions {
  pointguard::app::dds::MonitorOptions monitor;
  pointguard::app::dds::DdsCliOptions dds;
};

const bool kMonitorRegistered = pointguard::app::RegisterCommand(
    "monitor", "subscribe to the DDS topics and print their rates and last values",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<MonitorCommandOptions>();
      cmd.add_option("--duration", opts->monitor.duration, "seconds to run (0: until Ctrl-C)")
          ->capture_default_str();
      cmd.add_option("--interval", opts->monitor.interval, "seconds between reports")
          ->capture_default_str();
      cmd.add_option("--topics", opts->monitor.topics,
                     "topics to watch (default all): joint_states targets collision command "
                     "target_right target_left")
          ->delimiter(',');
      pointguard::app::dds::AddDdsOptions(cmd, opts->dds);
      return [opts] {
        using namespace pointguard::app;
        opts->monitor.config = opts->dds.Config();
        opts->monitor.domain_id = opts->dds.DomainId();
        const ScopedStopHandlers stop_handlers;
        dds::RunMonitor(opts->monitor, stdout);
        return 0;
      };
    });

}  // namespace
