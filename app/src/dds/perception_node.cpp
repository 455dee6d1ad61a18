#include "pointguard/app/dds/perception_node.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/app/pipeline/perception_stage.h"
#include "pointguard/app/pipeline/pointing.h"
#include "pointguard/app/pipeline/sim_world.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/perception/frame_source.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/target_motion.h"
#include "pointguard/app/hands.h"

namespace pointguard::app::dds {
namespace {

namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

// The sim in the loop: renders what the head cameras see from the robot's latest published
// posture, and remembers the poses of that capture for the perception step.
class SimInTheLoop {
 public:
  SimInTheLoop(const PerceptionNodeOptions& options, const Participant& participant)
      : model_(robot_sim::LoadRobotModel(options.model.empty() ? robot_sim::DefaultRobotModelPath()
                                                               : options.model)),
        ws_(model_),
        q_(InitialPosture(model_)),
        world_(model_, options.sim_settings, options.sim_rate_hz, options.sim, q_),
        joint_states_(participant, kJointStatesTopic),
        seed_(options.sim_settings.seed),
        duration_s_(options.sim_settings.duration_s) {}

  const SimWorld& world() const { return world_; }
  std::int64_t robot_states() const { return robot_states_; }
  // The frame count of one pass: the motion's duration at the camera rate.
  std::size_t frames_per_pass() const {
    return static_cast<std::size_t>(
        std::max(1.0, std::floor(world_.rig().rate_hz * std::max(0.0, duration_s_) + 0.5)));
  }

  // perception::StereoRenderFunction.
  bool Render(std::int64_t t_ns, cv::Mat& left, cv::Mat& right) {
    UpdatePosture();
    datasets::StereoFrame frame;
    const SimCapture capture = world_.Render(1e-9 * static_cast<double>(t_ns), q_, (seed_ << 32) + frame_++, frame);
    left = frame.left;
    right = frame.right;
    X_WC0_ = capture.X_WC0;
    control::ForwardKinematics(model_, q_, ws_);
    X_BW_ = ws_.X_WB().inverse();
    return true;
  }
  const Eigen::Isometry3d& X_WC0() const { return X_WC0_; }  // of the last render
  const Eigen::Isometry3d& X_BW() const { return X_BW_; }    // of the last render

 private:
  // The generator's posture: what the control node starts in and holds until targets come.
  static Eigen::VectorXd InitialPosture(const control::RobotModel& model) {
    return robot_sim::GeneratePosture(model);
  }

  // Takes the latest rt/joint_states; joints are matched by name, unknown names ignored.
  void UpdatePosture() {
    states_.clear();
    if (joint_states_.Take(&states_) == 0) return;
    const std::vector<std::string>& names = joint_states_.names();
    if (names != names_) {
      names_ = names;
      index_.assign(names_.size(), -1);
      for (std::size_t i = 0; i < names_.size(); ++i) index_[i] = model_.FindJoint(names_[i]);
    }
    const JointStateSample& latest = states_.back();
    for (std::uint32_t i = 0; i < latest.joint_count && i < index_.size(); ++i) {
      if (index_[i] >= 0 && std::isfinite(latest.position[i])) q_[index_[i]] = latest.position[i];
    }
    robot_states_ += static_cast<std::int64_t>(states_.size());
  }

  control::RobotModel model_;
  control::KinematicsWorkspace ws_;
  Eigen::VectorXd q_;
  SimWorld world_;
  Reader<JointStateSample> joint_states_;
  std::vector<JointStateSample> states_;
  std::vector<std::string> names_;
  std::vector<int> index_;  // model joint of each name, -1 when the model has none
  std::uint64_t seed_;
  std::uint64_t frame_ = 0;
  double duration_s_;  // [s] of one pass of the motion
  std::int64_t robot_states_ = 0;
  Eigen::Isometry3d X_WC0_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_BW_ = Eigen::Isometry3d::Identity();
};

// One pass over the input: the frame source and the perception that reads it.
struct Pass {
  std::unique_ptr<perception::StereoFrameSource> source;
  std::unique_ptr<PerceptionStage> perception;
};

Pass OpenDatasetPass(const PerceptionNodeOptions& options) {
  if (!fs::is_directory(options.dataset)) {
    throw std::runtime_error("--dataset: '" + options.dataset.string() + "' is not a directory");
  }
  auto source = std::make_unique<perception::DatasetFrameSource>(options.dataset);
  const auto& targets = source->reader().targets();
  if (!targets) {
    throw std::runtime_error("--dataset: " + options.dataset.string() +
                             ": no mav0/targets0/sensor.yaml: nothing to track");
  }
  auto stage = PerceptionStage::Fixed(source->rig(), *targets, options.settings, Eigen::Isometry3d::Identity());
  return {std::move(source), std::move(stage)};
}

Pass OpenCameraPass(const PerceptionNodeOptions& options) {
  if (options.calibration.empty()) {
    throw std::runtime_error("--camera needs --calibration DIR (cam0/sensor.yaml and cam1/sensor.yaml)");
  }
  perception::CameraSourceSettings settings;
  perception::ParseCameraSpec(options.camera, settings);
  const FixedRig fixed = ReadFixedRig(options.calibration, options.targets);
  settings.rig = fixed.rig;
  auto stage = PerceptionStage::Fixed(settings.rig, fixed.targets, options.settings, Eigen::Isometry3d::Identity());
  return {std::make_unique<perception::CameraFrameSource>(std::move(settings)), std::move(stage)};
}

Pass OpenSimPass(const PerceptionNodeOptions& options, SimInTheLoop& sim) {
  auto source = std::make_unique<perception::SimFrameSource>(
      sim.world().rig(), [&sim](std::int64_t t_ns, cv::Mat& left, cv::Mat& right) { return sim.Render(t_ns, left, right); },
      0, sim.frames_per_pass());
  return {std::move(source), PerceptionStage::Head(sim.world().rig(), sim.world().targets(), options.settings)};
}

// A tracked target in F as the bridge publishes it, in B (X_BF), at `now_ns`.
TargetSample ToSample(const perception::TrackedTarget& target, const Eigen::Isometry3d& X_BF, std::int64_t now_ns) {
  TargetSample sample;
  sample.id = static_cast<std::uint32_t>(target.id);
  sample.hand = ToControlHand(target.hand);
  sample.p_BT = X_BF * target.p_BT;
  sample.v_BT = X_BF.linear() * target.v_BT;
  sample.visible = target.visible;
  sample.stale_age = target.age_s;
  sample.stamp_ns = now_ns - static_cast<std::int64_t>(std::llround(target.age_s * 1e9));
  return sample;
}

const char* SourceName(PerceptionSource source) {
  switch (source) {
    case PerceptionSource::kDataset: return "dataset";
    case PerceptionSource::kCamera: return "camera";
    case PerceptionSource::kSim: return "sim";
  }
  return "?";
}

}  // namespace

PerceptionNodeReport RunPerceptionNode(const PerceptionNodeOptions& options, std::FILE* log) {
  if (!(options.speed > 0.0)) {
    throw std::runtime_error("--speed: " + std::to_string(options.speed) + " must be > 0");
  }
  if (!(options.duration >= 0.0)) {
    throw std::runtime_error("--duration: " + std::to_string(options.duration) + " must be >= 0");
  }
  if (options.source == PerceptionSource::kSim && !(options.sim_rate_hz > 0.0)) {
    throw std::runtime_error("--rate: " + std::to_string(options.sim_rate_hz) + " must be > 0");
  }
  perception::ValidateTargetPerceptionSettings(options.settings);
  Participant participant(options.domain_id, options.config);
  StatePublisherConfig publisher_config;
  publisher_config.publish_robot_state = false;  // the control node owns it
  StatePublisher publisher(participant, publisher_config);
  std::optional<SimInTheLoop> sim;
  if (options.source == PerceptionSource::kSim) {
    sim.emplace(options, participant);
  }
  auto open = [&]() -> Pass {
    switch (options.source) {
      case PerceptionSource::kDataset: return OpenDatasetPass(options);
      case PerceptionSource::kCamera: return OpenCameraPass(options);
      case PerceptionSource::kSim: return OpenSimPass(options, *sim);
    }
    throw std::logic_error("unknown perception source");
  };

  PerceptionNodeReport report;
  const auto start = SteadyClock::now();
  const auto end = start + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(options.duration));
  auto finished = [&] {
    return StopRequested() || (options.duration > 0.0 && SteadyClock::now() >= end);
  };
  TargetsSample sample;
  datasets::StereoFrame frame;
  do {
    Pass pass = open();
    if (report.passes == 0) {
      std::fprintf(log, "perception-node: %s %s, %zu targets, domain %u, %s\n", SourceName(options.source),
                   pass.source->description().c_str(), pass.perception->targets().targets.size(), options.domain_id,
                   Describe(options.config).c_str());
      std::fflush(log);
    }
    ++report.passes;
    const auto pass_start = SteadyClock::now();
    std::int64_t first_t_ns = -1;
    for (;;) {
      if (finished()) break;
      const perception::FrameStatus status = pass.source->Next(frame);
      if (status == perception::FrameStatus::kEnd) {
        if (!pass.source->last_error().empty()) {
          std::fprintf(log, "perception-node: input ended: %s\n", pass.source->last_error().c_str());
        }
        break;
      }
      if (status == perception::FrameStatus::kDropped) {
        ++report.dropped_frames;
        continue;
      }
      // Recordings and the sim play at their own timestamps; a live frame is already due.
      if (first_t_ns < 0) first_t_ns = frame.t_ns;
      const double offset_s = static_cast<double>(frame.t_ns - first_t_ns) * 1e-9 / options.speed;
      std::this_thread::sleep_until(pass_start + std::chrono::duration_cast<SteadyClock::duration>(
                                                     std::chrono::duration<double>(offset_s)));
      const Eigen::Isometry3d X_WC0 = sim ? sim->X_WC0() : Eigen::Isometry3d::Identity();
      const PerceptionResult& result = pass.perception->Process(frame, X_WC0);
      // F is B for the fixed rigs (X_WF = X_WB = identity) and W for the head cameras.
      const Eigen::Isometry3d X_BF = (sim ? sim->X_BW() : Eigen::Isometry3d::Identity()) * result.handoff.X_WF;
      ++report.frames;
      const std::int64_t now_ns = WallClockNs();
      sample.stamp_ns = now_ns;
      sample.count = 0;
      for (const auto& target : result.targets) {
        if (target.state == perception::TrackState::kLost || sample.count == TargetsSample::kCapacity) continue;
        sample.targets[sample.count++] = ToSample(target, X_BF, now_ns);
      }
      publisher.PushTargets(sample);
    }
  } while (options.loop && !finished());
  publisher.Flush(1'000'000'000);
  report.published = publisher.stats();
  if (sim) report.robot_states = sim->robot_states();
  return report;
}

}  // namespace pointguard::app::dds
