// `pointguard monitor`: subscribes to the DDS topics and prints their rates and last values.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pointguard/app/command.h"
#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/monitor.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

struct MonitorCommandOptions {
  pointguard::app::dds::MonitorOptions monitor;
  std::string dds_config;
  int domain = -1;
};

const bool kRegistered = pointguard::app::RegisterCommand(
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
      cmd.add_option("--domain", opts->domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")
          ->check(CLI::Range(0, 232));
      cmd.add_option("--dds-config", opts->dds_config,
                     "Cyclone DDS configuration (file, file:// URI or XML) instead of "
                     "CYCLONEDDS_URI or the shipped loopback-only one");
      return [opts] {
        using namespace pointguard::app;
        opts->monitor.config = dds::ResolveDomainConfig(opts->dds_config);
        opts->monitor.domain_id = opts->domain >= 0 ? static_cast<std::uint32_t>(opts->domain)
                                                    : dds::DomainIdFromEnvironment();
        const ScopedStopHandlers stop_handlers;
        dds::RunMonitor(opts->monitor, stdout);
        return 0;
      };
    });

}  // namespace
