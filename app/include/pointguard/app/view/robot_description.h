#pragma once
// The robot as the controller sees it, for viewers: frame names, the frames fixed to links
// (B's alias `base`, the named points, the cameras' optical frames) and a URDF of the model
// whose links carry the collision primitives (a capsule is a cylinder and two spheres).
//
// Frames are the model's: every link is named after its joint, the root is `world` (W).
// RViz2 and Foxglove read the URDF from rt/robot_description and pose it from rt/tf.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::app::view {

inline constexpr std::string_view kWorldFrame = "world";
// The alias of the heel frame B that every pointguard message's header names.
inline constexpr std::string_view kBaseFrame = "base";
inline constexpr std::string_view kLeftCameraFrame = "camera0_optical_frame";   // C0
inline constexpr std::string_view kRightCameraFrame = "camera1_optical_frame";  // C1

// The stereo cameras' optical frames in one link (control::kWorld for W).
struct CameraMount {
  int link = control::kWorld;
  Eigen::Isometry3d X_LC0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_LC1 = Eigen::Isometry3d::Identity();
};

// The simulated head rig at the model's `camera` point; nullopt for a model without one.
std::optional<CameraMount> HeadCameraMount(const control::RobotModel& model);
// A rig fixed in B (a dataset's or calibration's T_BS).
CameraMount FixedCameraMount(const control::RobotModel& model, const calibration::StereoRig& rig);

// A frame fixed to another: X_PF is its pose in `parent`.
struct FixedFrame {
  std::string name;
  std::string parent;
  Eigen::Isometry3d X_PF = Eigen::Isometry3d::Identity();
};

// The frame name of a link: its joint's name, `world` for control::kWorld.
std::string LinkFrame(const control::RobotModel& model, int link);

// `base` on B's link, one frame per named point, and the two optical frames when `cameras`
// is given. A name that a link already has is left out (the link is that frame).
std::vector<FixedFrame> FixedFrames(const control::RobotModel& model, const std::optional<CameraMount>& cameras);

// The URDF of `model`: link `world`, one link per joint with its joint (revolute or
// prismatic, origin, axis, limits), the segments' primitives as visual and collision
// geometry of their links, and `fixed` as fixed joints to empty links.
std::string RobotUrdf(const control::RobotModel& model, const std::vector<FixedFrame>& fixed);

// Fixed-axis roll, pitch, yaw (URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation.
Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R);

}  // namespace pointguard::app::view
