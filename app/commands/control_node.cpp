// `pointguard control-node`: the 200 Hz controller on the simulated robot, fed over DDS.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pointguard/app/command.h"
#include "pointguard/app/dds/cli_options.h"
#include "pointguard/app/dds/control_node.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

struct ControlNodeCommandOptions {
  pointguard::app::dds::ControlNodeOptions node;
  pointguard::app::dds::DdsCliOptions dds;
  std::vector<std::string> targets;
  std::string lost_policy = "hold_last";
  std::string occlusion = "off";
  bool no_realtime = false;
  bool no_visualization = false;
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

// Each id once and each hand once, as targets0/sensor.yaml requires.
std::vector<pointguard::app::dds::KnownTarget> ParseTargets(const std::vector<std::string>& texts) {
  std::vector<pointguard::app::dds::KnownTarget> targets;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const pointguard::app::dds::KnownTarget target = ParseTarget(texts[i]);
    for (std::size_t j = 0; j < targets.size(); ++j) {
      if (targets[j].id == target.id) {
        throw std::runtime_error("--targets: '" + texts[i] + "': id " + std::to_string(target.id) +
                                 " is already given as '" + texts[j] + "'; one hand per id");
      }
      if (targets[j].hand == target.hand) {
        throw std::runtime_error("--targets: '" + texts[i] + "': that hand already follows '" + texts[j] +
                                 "'; one target per hand");
      }
    }
    targets.push_back(target);
  }
  return targets;
}

const bool kControlNodeRegistered = pointguard::app::RegisterCommand(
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
                     "seconds after which a target is stale: its hand is lost and follows --lost-target")
          ->check(pointguard::app::Seconds(3600))
          ->capture_default_str();
      cmd.add_option("--lost-target", opts->lost_policy,
                     "what a hand does when its target is lost (perception died, tag out of view): "
                     "hold_last keeps its last goal, return_to_rest brings it back to its rest posture")
          ->check(CLI::IsMember({"hold_last", "return_to_rest"}))
          ->capture_default_str();
      cmd.add_option("--occlusion-avoidance", opts->occlusion,
                     "the gaze-line capsules that keep the arms out of the cameras' view: on or off")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str();
      cmd.add_flag("--head-cameras", opts->node.head_cameras,
                   "the targets are tag cards seen by the robot's head cameras (perception-node --sim): "
                   "pointing defaults as in 'run --sim' (gaze capsule from the tag size, upright torso)");
      cmd.add_option("--calibration", opts->node.calibration,
                     "the targets are seen by a stereo rig fixed in B (perception-node --dataset or --camera): "
                     "its directory with cam0/ and cam1/ sensor.yaml (a dataset works); the gaze capsules "
                     "start at its cameras' midpoint")
          ->excludes("--head-cameras");
      cmd.add_option("--fifo-priority", opts->node.realtime.fifo_priority,
                     "SCHED_FIFO priority of the control thread, when permitted")
          ->check(CLI::Range(1, 99))
          ->capture_default_str();
      cmd.add_flag("--no-realtime", opts->no_realtime,
                   "do not ask for SCHED_FIFO and mlockall (by default both are tried and the "
                   "node says whether they were granted)");
      cmd.add_flag("--no-visualization", opts->no_visualization,
                   "do not publish rt/robot_description, rt/tf, rt/tf_static and rt/pointguard/markers");
      pointguard::app::dds::AddDdsOptions(cmd, opts->dds);
      return [opts] {
        using namespace pointguard::app;
        opts->node.gate.targets = ParseTargets(opts->targets);
        opts->node.lost_policy = pointguard::app::ParseLostTargetPolicy(opts->lost_policy);
        opts->node.occlusion_avoidance = opts->occlusion == "on";
        if (opts->no_realtime) opts->node.realtime.fifo = opts->node.realtime.lock_memory = false;
        opts->node.visualization = !opts->no_visualization;
        opts->node.config = opts->dds.Config();
        opts->node.domain_id = opts->dds.DomainId();
        const ScopedStopHandlers stop_handlers;
        const dds::ControlNodeReport report = dds::RunControlNode(opts->node, stderr);
        dds::PrintControlNodeReport(report, stdout);
        return 0;
      };
    });

}  // namespace
