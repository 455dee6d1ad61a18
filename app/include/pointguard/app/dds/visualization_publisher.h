#pragma once
// ROS 2 visualisation of the robot, for RViz2 and Foxglove, on its own thread:
//
//   rt/robot_description    std_msgs/String         the URDF (view/robot_description.h); reliable,
//                                                    transient local, keep-last 1: a late joiner gets it
//   rt/tf_static            tf2_msgs/TFMessage      frames fixed to links (`base`, named points, the
//                                                    cameras' optical frames); transient local
//   rt/tf                   tf2_msgs/TFMessage      every joint's link in its parent, at tf_rate_hz
//   rt/pointguard/markers   visualization_msgs/MarkerArray   capsules coloured by zone, the closest
//                                                    pair's line and distance, gaze capsules, targets,
//                                                    goals, every markers_every-th TF period
//
// The control thread hands over a VisualizationSample with PushState (one copy into a
// lock-free latest-value mailbox: it never waits, allocates or fails); the perception or input
// thread hands over the tracked targets with PushTargets. The publisher thread wakes on its own
// absolute deadlines and publishes the newest state only: a lockstep run faster than real time
// is shown at the publisher's rate, not the tick rate.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/samples.h"
#include "pointguard/app/dds/visualization_sample.h"
#include "pointguard/app/view/robot_description.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::app::dds {

inline constexpr std::string_view kRobotDescriptionTopic = "rt/robot_description";
inline constexpr std::string_view kTfTopic = "rt/tf";
inline constexpr std::string_view kTfStaticTopic = "rt/tf_static";
inline constexpr std::string_view kMarkersTopic = "rt/pointguard/markers";
inline constexpr std::string_view kStringType = "std_msgs::msg::dds_::String_";
inline constexpr std::string_view kTfMessageType = "tf2_msgs::msg::dds_::TFMessage_";
inline constexpr std::string_view kMarkerArrayType = "visualization_msgs::msg::dds_::MarkerArray_";

struct VisualizationConfig {
  std::vector<std::string> segment_names;  // the collision world's, what primitives index
  double d_a = 0.04;  // [m] a segment whose closest pair is nearer is yellow
  double d_b = 0.01;  // [m] ... red
  std::optional<view::CameraMount> cameras;  // where the optical frames go; none: no camera frames
  double tf_rate_hz = 60.0;
  int markers_every = 2;  // TF periods per MarkerArray: 30 Hz at the default rate
};

struct VisualizationStats {
  std::uint64_t states_pushed = 0;
  std::uint64_t tf_written = 0;
  std::uint64_t markers_written = 0;
  std::uint64_t static_written = 0;  // robot_description and tf_static, once each
  std::uint64_t write_errors = 0;
};

class VisualizationPublisher {
 public:
  // Creates the four writers, publishes robot_description and tf_static and starts the thread.
  // `model` must outlive the publisher. Throws std::runtime_error naming the topic on a DDS error.
  VisualizationPublisher(const Participant& participant, const control::RobotModel& model, VisualizationConfig config);
  ~VisualizationPublisher();  // stops the thread, deletes the writers
  VisualizationPublisher(const VisualizationPublisher&) = delete;
  VisualizationPublisher& operator=(const VisualizationPublisher&) = delete;

  // One producer thread each. Never block, allocate or fail.
  void PushState(const VisualizationSample& sample) noexcept;
  void PushTargets(const TargetsSample& sample) noexcept;  // tracked targets, in B

  const std::string& urdf() const;
  VisualizationStats stats() const;
  std::uint32_t MatchedMarkerReaders() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The publisher of `controller`'s robot (its model, world segments and zones), cameras at
// `cameras`. The controller's model must outlive it.
std::unique_ptr<VisualizationPublisher> MakeVisualizationPublisher(const Participant& participant,
                                                                   const control::Controller& controller,
                                                                   const std::optional<view::CameraMount>& cameras);

}  // namespace pointguard::app::dds
