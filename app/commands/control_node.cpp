// `pointguard control-node`: the 200 Hz controller on the simulated robot, fed over DDS.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pointguard/app/command.h"
#include "pointguard/app/dds/control_node.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

struct ControlNodeCommandOptions {
  pointguard::app::dds::ControlNodeOptions node;
  std::string dds_config;
  int domain = -1;
  std::vector<std::string> targets;
};

// "ID:right" or "ID:left".
pointguard::app::dds::KnownTarget ParseTarget(const std::string& text) {
  using pointguard::app::dds::Hand;
  const auto colon = text.find(':');
  const std::string hand = colon == std::string::npos ? "" : text.substr(colon + 1);
  std::size_t used = 0;
  unsigned long id = 0;
  try {
    id = std::stoul(text.substr(0, colon), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != colon || (hand != "right" && hand != "left")) {
    throw std::runtime_error("--targets: '" + text + "' is not ID:right or ID:left");
  }
  return {static_cast<std::uint32_t>(id), hand == "left" ? Hand::kLeft : Hand::kRight};
}

const bool kRegistered = pointguard::app::RegisterCommand(
    "control-node",
    "the 200 Hz controller on the simulated robot: Targets and Commands in, state out, over DDS",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<ControlNodeCommandOptions>();
      cmd.add_option("--duration", opts->node.duration, "seconds to run (0: until Ctrl-C)")
          ->capture_default_str();
      cmd.add_option("--model", opts->node.model,
                     "robot model YAML (default: robot_sim/models/humanoid.yaml)");
      cmd.add_option("--targets", opts->targets,
                     "the target ids to accept and their hands, e.g. 0:right,1:left "
                     "(default: any id)")
          ->delimiter(',');
      cmd.add_option("--max-age", opts->node.gate.max_age,
                     "seconds after which a target is stale: its hand holds its last goal")
          ->capture_default_str();
      cmd.add_option("--domain", opts->domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")
          ->check(CLI::Range(0, 232));
      cmd.add_option("--dds-config", opts->dds_config,
                     "Cyclone DDS configuration (file, file:// URI or XML) instead of "
                     "CYCLONEDDS_URI or the shipped loopback-only one");
      return [opts] {
        using namespace pointguard::app;
        for (const auto& target : opts->targets) opts->node.gate.targets.push_back(ParseTarget(target));
        opts->node.config = dds::ResolveDomainConfig(opts->dds_config);
        opts->node.domain_id = opts->domain >= 0 ? static_cast<std::uint32_t>(opts->domain)
                                                 : dds::DomainIdFromEnvironment();
        const ScopedStopHandlers stop_handlers;
        const dds::ControlNodeReport report = dds::RunControlNode(opts->node, stderr);
        dds::PrintControlNodeReport(report, stdout);
        return 0;
      };
    });

}  // namespace
