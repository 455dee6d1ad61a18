// `pointguard perception-node`: stereo perception of a dataset, cameras or the sim,
// publishing Targets over DDS.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/dds/cli_options.h"
#include "pointguard/app/dds/perception_node.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/robot_sim/target_motion.h"

namespace {

namespace dds = pointguard::app::dds;

struct PerceptionNodeCommandOptions {
  dds::PerceptionNodeOptions node;
  dds::DdsCliOptions dds;
  std::string dataset, camera, sim;
};

int RunCommand(PerceptionNodeCommandOptions& o) {
  const int sources = !o.dataset.empty() + !o.camera.empty() + !o.sim.empty();
  if (sources != 1) throw std::runtime_error("give exactly one of --dataset DIR, --camera SPEC, --sim MOTION");
  if (!o.dataset.empty()) {
    o.node.source = dds::PerceptionSource::kDataset;
    o.node.dataset = o.dataset;
  } else if (!o.camera.empty()) {
    o.node.source = dds::PerceptionSource::kCamera;
    o.node.camera = o.camera;
  } else {
    o.node.source = dds::PerceptionSource::kSim;
    o.node.sim = o.sim;
  }
  o.node.config = o.dds.Config();
  o.node.domain_id = o.dds.DomainId();
  const pointguard::app::ScopedStopHandlers stop_handlers;
  const dds::PerceptionNodeReport report = dds::RunPerceptionNode(o.node, stderr);
  std::printf("perception-node: frames=%lld dropped_frames=%lld passes=%lld robot_states=%lld "
              "targets_published=%llu points_published=%llu\n",
              static_cast<long long>(report.frames), static_cast<long long>(report.dropped_frames),
              static_cast<long long>(report.passes), static_cast<long long>(report.robot_states),
              static_cast<unsigned long long>(report.published.targets_written),
              static_cast<unsigned long long>(report.published.points_written));
  return 0;
}

std::string MotionNames() {
  std::string names;
  for (const auto& name : pointguard::robot_sim::TargetMotion::Names()) names += (names.empty() ? "" : ", ") + name;
  return names;
}

const bool kPerceptionNodeRegistered = pointguard::app::RegisterCommand(
    "perception-node",
    "stereo AprilTag perception of a dataset, cameras or the sim, in real time, publishing the targets over DDS",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<PerceptionNodeCommandOptions>();
      cmd.add_option("--dataset", opts->dataset, "ASL/EuRoC stereo dataset with mav0/targets0/sensor.yaml");
      cmd.add_option("--camera", opts->camera,
                     "stereo input through cv::VideoCapture: 'L,R' (device index, path, video file, image "
                     "pattern like left_%04d.png, URL), 'sbs:INPUT' (both eyes side by side) or "
                     "'L_PIPE || R_PIPE' (GStreamer); needs --calibration");
      cmd.add_option("--sim", opts->sim,
                     "the renderer in the loop: head cameras at the posture on rt/joint_states, targets "
                     "moving as " + MotionNames());
      cmd.add_option("--calibration", opts->node.calibration,
                     "--camera: directory with cam0/ and cam1/ sensor.yaml (a calibrate output or a dataset)");
      cmd.add_option("--targets", opts->node.targets,
                     "--camera: targets0 sensor.yaml (default: the calibration's, else tag36h11 ids 0 right, "
                     "1 left, 8 cm)");
      cmd.add_option("--rate", opts->node.sim_rate_hz, "--sim: camera rate [Hz]")->capture_default_str();
      cmd.add_option("--sim-duration", opts->node.sim_settings.duration_s,
                     "--sim: seconds of target motion per pass")
          ->capture_default_str();
      cmd.add_option("--seed", opts->node.sim_settings.seed, "--sim: textures, random walk and noise")
          ->capture_default_str();
      cmd.add_option("--model", opts->node.model, "--sim: robot model YAML (default robot_sim/models/humanoid.yaml)");
      cmd.add_flag("--loop", opts->node.loop, "start over at the end of the input");
      cmd.add_option("--speed", opts->node.speed, "playback speed of recordings and the sim (2: twice real time)")
          ->capture_default_str();
      cmd.add_option("--duration", opts->node.duration,
                     "seconds to run (0: to the end of the input, or until Ctrl-C with --loop)")
          ->capture_default_str();
      dds::AddDdsOptions(cmd, opts->dds);
      return [opts] { return RunCommand(*opts); };
    });

}  // namespace
