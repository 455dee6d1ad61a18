#include "run_setup.h"

#include <filesystem>
#include <stdexcept>

#include "pointguard/app/pipeline/pointing.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/target_motion.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;

}  // namespace

Eigen::VectorXd InitialPosture(const control::RobotModel& model) {
  return robot_sim::GeneratePosture(model);
}

control::RobotModel LoadModel(const std::string& path) {
  return robot_sim::LoadRobotModel(path.empty() ? robot_sim::DefaultRobotModelPath() : fs::path(path));
}

std::optional<Eigen::Vector3d> FixedCameraInB(const RunSetup& s) {
  if (s.world) return std::nullopt;
  return s.perception->rig().CentreInB();
}

std::optional<robot_sim::WalkCommand> RunWalk(bool sim, bool walk) {
  if (!sim || !walk) return std::nullopt;
  robot_sim::WalkCommand command;
  command.distance = 0.4;  // m
  return command;
}

RunSetup Setup(const RunOptions& o) {
  RunSetup s(o, std::make_unique<control::RobotModel>(LoadModel(o.model)));
  s.config.controller = control::ControllerConfig::FromModel(s.model);
  if (!o.config_file.empty()) {
    s.config_text = ReadRunConfigText(o.config_file);
    ApplyRunConfigText(s.config_text, o.config_file, s.config);
  }
  if (o.duration_s) {
    if (!(*o.duration_s > 0)) throw std::runtime_error("--duration: " + std::to_string(*o.duration_s) + " s is not positive");
    s.config.sim.duration_s = *o.duration_s;
  }
  if (o.occlusion_avoidance) s.config.sim.occlusion_avoidance = *o.occlusion_avoidance;
  if (o.walk) s.config.sim.walk = *o.walk;
  s.q0 = InitialPosture(s.model);
  {
    control::KinematicsWorkspace ws(s.model);
    control::ForwardKinematics(s.model, s.q0, ws);
    s.X_WB0 = ws.X_WB();
  }
  s.realtime = o.realtime || o.source == SourceKind::kCamera;
  const perception::TargetPerceptionSettings& ps = s.config.perception;
  switch (o.source) {
    case SourceKind::kSim: {
      s.world = std::make_unique<SimWorld>(s.model, s.config.sim, s.config.perception_rate_hz, o.input, s.q0);
      s.perception = PerceptionStage::Head(s.world->rig(), s.world->targets(), ps);
      s.start_ns = kSimStartNs;
      s.duration_ns = static_cast<std::int64_t>(std::llround(s.config.sim.duration_s * 1e9));
      s.has_truth = true;
      break;
    }
    case SourceKind::kDataset: {
      if (!fs::is_directory(o.input)) throw std::runtime_error("--dataset: '" + o.input + "' is not a directory");
      auto source = std::make_unique<perception::DatasetFrameSource>(o.input);
      s.reader = &source->reader();
      if (!s.reader->targets()) {
        throw std::runtime_error("--dataset: '" + o.input + "' has no mav0/targets0/sensor.yaml: nothing to point at");
      }
      if (s.reader->size() == 0) throw std::runtime_error("--dataset: '" + o.input + "' has no frames");
      s.perception = PerceptionStage::Fixed(s.reader->rig(), *s.reader->targets(), ps, s.X_WB0);
      s.start_ns = s.reader->timestamps_ns().front();
      const std::int64_t span = s.reader->timestamps_ns().back() - s.start_ns;
      const double rate = s.reader->rig().rate_hz > 0 ? s.reader->rig().rate_hz : 10.0;
      s.duration_ns = span + static_cast<std::int64_t>(std::llround(1e9 / rate));
      if (o.duration_s) s.duration_ns = std::min(s.duration_ns, static_cast<std::int64_t>(std::llround(*o.duration_s * 1e9)));
      s.reader->CheckFrameGaps(std::max<std::int64_t>(10'000'000'000, std::llround(100e9 / rate)), s.start_ns + s.duration_ns,
                               "the run would step its control loop through the whole gap; split the dataset, or end "
                               "the run before the gap with --duration");
      s.has_truth = !s.reader->ground_truth().empty();
      s.source = std::move(source);
      break;
    }
    case SourceKind::kCamera: {
      if (o.calibration.empty()) throw std::runtime_error("--camera needs --calibration DIR (cam0/sensor.yaml and cam1/sensor.yaml)");
      perception::CameraSourceSettings cs;
      perception::ParseCameraSpec(o.input, cs);
      FixedRig fixed = ReadFixedRig(o.calibration, o.targets);
      cs.rig = fixed.rig;
      s.perception = PerceptionStage::Fixed(cs.rig, fixed.targets, ps, s.X_WB0);
      s.source = std::make_unique<perception::CameraFrameSource>(cs);
      s.duration_ns = o.duration_s ? static_cast<std::int64_t>(std::llround(*o.duration_s * 1e9)) : 0;
      break;
    }
  }
  // The gaze capsules sized from the cards and the rig; the file's controller fields win.
  ApplyPointingDefaults(s.perception->targets(), s.perception->rig(), s.world != nullptr, s.config.controller);
  if (!s.config_text.empty()) {
    RunConfig from_file = s.config;
    ApplyRunConfigText(s.config_text, o.config_file, from_file);
    s.config.controller = from_file.controller;
  }
  return s;
}

}  // namespace pointguard::app
