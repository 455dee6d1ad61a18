#pragma once
// The DDS bridge's plain data: what the control, perception and runtime code hand to the
// publisher and receive from the subscriber. Fixed capacity, trivially copyable, no strings:
// names (joints, segments) are given once when a publisher is built, and samples refer to
// them by index. Nothing here depends on Cyclone DDS or on the controller's internals (the
// hand is the controller's vocabulary).
//
// Time stamps are int64 nanoseconds of the wall clock (CLOCK_REALTIME), as ROS 2 stamps
// are, so that two processes (or two machines with synchronised clocks) can compare them.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "pointguard/control/controller.h"

namespace pointguard::app::dds {

// The wall-clock time [ns] that stamps samples.
inline std::int64_t WallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The robot's hands; their values are the wire values (pointguard_msgs Target_Constants::HAND_*).
// A received sample may hold any uint8 value until a gate has checked it.
using Hand = control::Hand;

// sensor_msgs/JointState of one control tick. Invariant: joint_count equals the number of
// joint names the publisher was built with; entries past joint_count are ignored.
struct JointStateSample {
  static constexpr std::size_t kCapacity = 64;  // joints; a humanoid model has ~20-50
  std::int64_t stamp_ns = 0;
  std::uint32_t joint_count = 0;
  std::array<double, kCapacity> position{};  // q [rad] or [m]
  std::array<double, kCapacity> velocity{};  // qdot [rad/s] or [m/s]
};

// One tracked target, as perception reports it.
struct TargetSample {
  std::uint32_t id = 0;  // AprilTag id
  Hand hand = Hand::kRight;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();  // [m] target T in the base frame B
  Eigen::Vector3d v_BT = Eigen::Vector3d::Zero();  // [m/s]
  bool visible = false;                            // seen in the latest perception frame
  double stale_age = 0.0;                          // [s] since the last observation
  std::int64_t stamp_ns = 0;                       // time of the last observation
};

// pointguard_msgs/Targets: every target of one perception frame. Invariant: count <= kCapacity.
struct TargetsSample {
  static constexpr std::size_t kCapacity = 16;  // the IDL bound of Targets_::targets
  std::int64_t stamp_ns = 0;                    // perception frame time
  std::uint32_t count = 0;
  std::array<TargetSample, kCapacity> targets{};
};

// geometry_msgs/PointStamped of one hand's target (rt/pointguard/target_right|left).
struct PointStampedSample {
  std::int64_t stamp_ns = 0;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();  // [m] in B
};

enum class Zone : std::uint8_t { kGreen = 0, kYellow = 1, kOrange = 2 };

// Two collision segments, by index into the publisher's segment names.
struct CollisionPairSample {
  std::uint16_t segment_a = 0;  // the moving segment, carrying p_1
  std::uint16_t segment_b = 0;
  double distance = 0.0;        // d [m]
};

// pointguard_msgs/CollisionStatus of one control tick. Invariant: yellow_count <= kCapacity.
struct CollisionStatusSample {
  static constexpr std::size_t kCapacity = 64;  // the IDL bound of yellow_pairs
  std::int64_t stamp_ns = 0;
  CollisionPairSample closest;
  double blending = 0.0;       // f(d) in [0, 1]
  double virtual_force = 0.0;  // F = k (d_a - d) when d < d_a
  Zone zone = Zone::kGreen;
  Eigen::Vector3d p_B1 = Eigen::Vector3d::Zero();  // [m] witness point on segment_a, in B
  Eigen::Vector3d p_B2 = Eigen::Vector3d::Zero();  // [m] witness point on segment_b, in B
  std::uint32_t yellow_count = 0;
  std::array<CollisionPairSample, kCapacity> yellow_pairs{};  // every pair with d <= d_a
};

// The wire values of pointguard_msgs Command_Constants.
enum class CommandKind : std::uint8_t {
  kEnableOcclusionAvoidance = 0,
  kDisableOcclusionAvoidance = 1,
  kAttachObject = 2,  // body schema: a capsule held by `hand`
  kDetachObject = 3,
  kSetAvoidanceMode = 4,
  kSetManualTarget = 5,
  kClearManualTarget = 6,
};
// Command_Constants::MODE_*: paper, multi-pair and qp (controller_config.h).
enum class AvoidanceMode : std::uint8_t { kClosestPair = 0, kAllYellowPairs = 1, kTaskQp = 2 };

// pointguard_msgs/Command: an operator's request. Fields a kind does not use are ignored.
struct CommandSample {
  std::int64_t stamp_ns = 0;
  CommandKind kind = CommandKind::kEnableOcclusionAvoidance;
  Hand hand = Hand::kRight;          // kAttachObject, kDetachObject, k*ManualTarget
  double object_radius = 0.0;        // [m] kAttachObject
  double object_length = 0.0;        // [m] kAttachObject
  AvoidanceMode avoidance_mode = AvoidanceMode::kClosestPair;  // kSetAvoidanceMode
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();  // [m] kSetManualTarget
};

}  // namespace pointguard::app::dds
