// `pointguard perception-node`: stereo perception of a dataset, publishing Targets over DDS.
#include <cstdio>
#include <memory>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/dds/perception_node.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

struct PerceptionNodeCommandOptions {
  pointguard::app::dds::PerceptionNodeOptions node;
  std::string dds_config;
  int domain = -1;
};

const bool kRegistered = pointguard::app::RegisterCommand(
    "perception-node",
    "stereo AprilTag perception of a dataset, in real time, publishing the targets over DDS",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<PerceptionNodeCommandOptions>();
      cmd.add_option("--dataset", opts->node.dataset,
                     "ASL/EuRoC stereo dataset with mav0/targets0/sensor.yaml")
          ->required();
      cmd.add_flag("--loop", opts->node.loop, "start over at the end of the dataset");
      cmd.add_option("--speed", opts->node.speed, "playback speed (2: twice real time)")
          ->capture_default_str();
      cmd.add_option("--duration", opts->node.duration,
                     "seconds to run (0: to the end of the dataset, or until Ctrl-C with --loop)")
          ->capture_default_str();
      cmd.add_option("--domain", opts->domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")
          ->check(CLI::Range(0, 232));
      cmd.add_option("--dds-config", opts->dds_config,
                     "Cyclone DDS configuration (file, file:// URI or XML) instead of "
                     "CYCLONEDDS_URI or the shipped loopback-only one");
      return [opts] {
        using namespace pointguard::app;
        opts->node.config = dds::ResolveDomainConfig(opts->dds_config);
        opts->node.domain_id = opts->domain >= 0 ? static_cast<std::uint32_t>(opts->domain)
                                                 : dds::DomainIdFromEnvironment();
        const ScopedStopHandlers stop_handlers;
        const dds::PerceptionNodeReport report = dds::RunPerceptionNode(opts->node, stderr);
        std::printf("perception-node: frames=%lld dropped_frames=%lld passes=%lld targets_published=%llu "
                    "points_published=%llu\n",
                    static_cast<long long>(report.frames), static_cast<long long>(report.dropped_frames),
                    static_cast<long long>(report.passes),
                    static_cast<unsigned long long>(report.published.targets_written),
                    static_cast<unsigned long long>(report.published.points_written));
        return 0;
      };
    });

}  // namespace
