#pragma once
// A run's DDS side: the participant and the state publisher, or nothing (--no-dds, or the
// config's dds.enabled: false). The push calls never block: they hand samples to the
// publisher's own thread, so the control thread may call them every tick.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "pointguard/app/dds/controller_samples.h"
#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/dds/visualization_publisher.h"
#include "pointguard/app/view/robot_description.h"
#include "pointguard/control/controller.h"
#include "pointguard/perception/tracker.h"

namespace pointguard::app {

struct DdsBridgeSettings {
  bool enabled = true;
  std::uint32_t domain_id = 0;
  std::string config;  // --dds-config form (dds::ResolveDomainConfig)
};

class DdsBridge {
 public:
  // `cameras`: where the stereo rig's optical frames are, for the visualisation topics.
  DdsBridge(const DdsBridgeSettings& settings, const control::RobotModel& model, const control::Controller& controller,
            const std::optional<view::CameraMount>& cameras);
  bool enabled() const { return publisher_ != nullptr; }
  const std::string& description() const { return description_; }

  // The control thread, every tick: joint states and the collision status.
  void PushState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const control::StepResult& result,
                 const Eigen::Isometry3d& X_BW);
  // The control thread, every tick: the robot as RViz2 and Foxglove draw it (q: as stepped).
  void PushVisualization(const control::Controller& controller, const Eigen::VectorXd& q,
                         const std::array<std::optional<Eigen::Vector3d>, control::kNumHands>& p_W_true);
  // The perception thread, every frame: the tracked targets (in F, with X_WF), sent in B.
  void PushTargets(std::span<const perception::TrackedTarget> targets, const Eigen::Isometry3d& X_WF,
                   const Eigen::Isometry3d& X_BW);
  // The summary's "dds" block.
  nlohmann::json Json() const;
  // Flushes what is queued (200 ms at most) and leaves the domain.
  void Close();

 private:
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::StatePublisher> publisher_;
  std::unique_ptr<dds::VisualizationPublisher> visualization_;  // RViz2, Foxglove
  dds::VisualizationSample visual_;
  std::string description_;
  dds::JointStateSample joint_state_;
  dds::CollisionStatusSample collision_;
  dds::TargetsSample targets_;
};

}  // namespace pointguard::app
