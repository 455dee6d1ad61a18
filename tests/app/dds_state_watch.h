#pragma once
// What a DDS test sees of a running control node: the joint states and collision statuses
// it publishes, the targets on the bus, and the hand tips those joint states put where
// (forward kinematics of the humanoid model, which the control node runs by default).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dds_test_support.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::app::dds::testing {

class StateWatch {
 public:
  explicit StateWatch(const Participant& participant)
      : states_(participant, kJointStatesTopic),
        collision_(participant, kCollisionTopic),
        targets_(participant, kTargetsTopic),
        model_(robot_sim::LoadRobotModel(HumanoidModelPath())),
        config_(control::ControllerConfig::FromModel(model_)),
        ws_(model_) {}

  void Poll() {
    taken_.clear();
    taken_collision_.clear();
    taken_targets_.clear();
    states_.Take(&taken_);
    collision_.Take(&taken_collision_);
    targets_.Take(&taken_targets_);
    if (!taken_.empty()) latest_ = taken_.back();
    state_count_ += taken_.size();
    target_messages_ += taken_targets_.size();
    for (const auto& c : taken_collision_) {
      min_distance_ = std::min(min_distance_, c.closest.distance);
      ++collision_count_;
    }
  }
  void PollFor(std::chrono::milliseconds span) {
    const auto end = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < end) {
      states_.WaitForData(DDS_MSECS(20));
      Poll();
    }
  }
  // Polls until `done` holds or `timeout` passes; true when it held.
  template <class Done>
  bool PollUntil(Done done, std::chrono::milliseconds timeout) {
    return WaitFor([&] {
      Poll();
      return done();
    }, timeout);
  }

  const JointStateSample& latest() const { return latest_; }
  std::uint64_t state_count() const { return state_count_; }
  std::uint64_t collision_count() const { return collision_count_; }
  std::uint64_t target_messages() const { return target_messages_; }
  double min_distance() const { return min_distance_; }  // [m] over every collision status so far
  std::size_t num_joints() const { return static_cast<std::size_t>(model_.num_joints()); }

  // The hand tip [m, W] of a joint state (joints in model order, as the control node
  // publishes them).
  Eigen::Vector3d HandTip(const JointStateSample& state, control::Hand hand) {
    Eigen::VectorXd q = model_.rest_configuration();
    const auto n = std::min<Eigen::Index>(state.joint_count, q.size());
    for (Eigen::Index i = 0; i < n; ++i) q[i] = state.position[static_cast<std::size_t>(i)];
    control::ForwardKinematics(model_, q, ws_);
    const std::string& tip = hand == control::Hand::kRight ? config_.right_tip : config_.left_tip;
    return ws_.PointInWorld(model_.points()[static_cast<std::size_t>(model_.PointIndex(tip))]);
  }
  // The hand tip at the model's rest configuration [m, W]: where return_to_rest sends it.
  Eigen::Vector3d RestHandTip(control::Hand hand) {
    JointStateSample rest;
    rest.joint_count = static_cast<std::uint32_t>(model_.num_joints());
    for (int i = 0; i < model_.num_joints(); ++i) {
      rest.position[static_cast<std::size_t>(i)] = model_.rest_configuration()[i];
    }
    return HandTip(rest, hand);
  }

 private:
  Reader<JointStateSample> states_;
  Reader<CollisionStatusSample> collision_;
  Reader<TargetsSample> targets_;
  std::vector<JointStateSample> taken_;
  std::vector<CollisionStatusSample> taken_collision_;
  std::vector<TargetsSample> taken_targets_;
  JointStateSample latest_;
  std::uint64_t state_count_ = 0, collision_count_ = 0, target_messages_ = 0;
  double min_distance_ = 1e9;
  control::RobotModel model_;
  control::ControllerConfig config_;
  control::KinematicsWorkspace ws_;
};

}  // namespace pointguard::app::dds::testing
