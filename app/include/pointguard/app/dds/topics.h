#pragma once
// Topic names and type names, following ROS 2's wire conventions (rmw_cyclonedds): a ROS
// topic /a/b is the DDS topic rt/a/b, and a ROS type pkg/msg/Name is the DDS type
// pkg::msg::dds_::Name_. QoS is ROS 2's default: reliable, volatile, keep-last 10, XCDR1.
#include <cstdint>
#include <string_view>

namespace pointguard::app::dds {

inline constexpr std::string_view kJointStatesTopic = "rt/joint_states";
inline constexpr std::string_view kTargetsTopic = "rt/pointguard/targets";
inline constexpr std::string_view kCollisionTopic = "rt/pointguard/collision";
inline constexpr std::string_view kCommandTopic = "rt/pointguard/command";
inline constexpr std::string_view kTargetRightTopic = "rt/pointguard/target_right";
inline constexpr std::string_view kTargetLeftTopic = "rt/pointguard/target_left";

inline constexpr std::string_view kJointStateType = "sensor_msgs::msg::dds_::JointState_";
inline constexpr std::string_view kPointStampedType = "geometry_msgs::msg::dds_::PointStamped_";
inline constexpr std::string_view kTargetsType = "pointguard_msgs::msg::dds_::Targets_";
inline constexpr std::string_view kCollisionStatusType =
    "pointguard_msgs::msg::dds_::CollisionStatus_";
inline constexpr std::string_view kCommandType = "pointguard_msgs::msg::dds_::Command_";

// header.frame_id of every message the bridge publishes: the robot base B.
inline constexpr std::string_view kBaseFrameId = "base";

inline constexpr std::int32_t kQosHistoryDepth = 10;  // keep-last, as ROS 2's default profile

}  // namespace pointguard::app::dds
