#pragma once
// A run's DDS side: the participant and the state publisher, or nothing (--no-dds, or the
// config's dds.enabled: false). The push calls never block: they hand samples to the
// publisher's own thread, so the control thread may call them every tick.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "pointguard/app/dds/controller_samples.h"
#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/state_publisher.h"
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
  DdsBridge(const DdsBridgeSettings& settings, const control::RobotModel& model, const control::Controller& controller);
  bool enabled() const { return publisher_ != nullptr; }
  const std::string& description() const { return description_; }

  // The control thread, every tick: joint states and the collision status.
  void PushState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const control::StepResult& result,
                 const Eigen::Isometry3d& X_BW);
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
  std::string description_;
  dds::JointStateSample joint_state_;
  dds::CollisionStatusSample collision_;
  dds::TargetsSample targets_;
};

}  // namespace pointguard::app
