#pragma once
// The default stereo head of the simulated humanoid, and the robot's own body as the
// renderer's occluders.
//
// The rig is two global-shutter cameras behind the visor, 6.5 cm apart (a human's
// interpupillary distance; ASIMO's eyes are as far apart), each 460 px focal length at
// 640 x 480 (70 deg horizontal, 55 deg vertical field of view) with mild barrel distortion,
// the right camera's intrinsics and mounting a little different from the left's, as in any
// real pair. The cameras sit at the model's `camera` point of the head_tilt link.
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/robot_sim/stereo_renderer.h"

namespace pointguard::robot_sim {

inline constexpr double kHeadBaselineM = 0.065;

// Left and right optical frames in the head link L (z up), centred on `p_LC` (the model's
// camera point) and looking along `axis_L` (the model's optical axis; the native head's is its
// x): C0 to the left of the axis, C1 to the right.
Eigen::Isometry3d HeadToLeftCamera(const Eigen::Vector3d& p_LC, const Eigen::Vector3d& axis_L = Eigen::Vector3d::UnitX());
Eigen::Isometry3d HeadToRightCamera(const Eigen::Vector3d& p_LC, const Eigen::Vector3d& axis_L = Eigen::Vector3d::UnitX());

// The default rig at width x height (intrinsics scale with the width from 640 x 480), with
// the head link at X_BL. Throws std::invalid_argument for a non-positive size or rate.
calibration::StereoRig HumanoidHeadRig(int width_px, int height_px, double rate_hz,
                                       const Eigen::Isometry3d& X_BL, const Eigen::Vector3d& p_LC,
                                       const Eigen::Vector3d& axis_L = Eigen::Vector3d::UnitX());

// The rig mounted on `model`'s camera (RobotModel::camera(): its point's link, offset and
// optical axis) for the kinematics in `ws`. Throws control::ModelError without a camera.
calibration::StereoRig HumanoidHeadRig(int width_px, int height_px, double rate_hz,
                                       const control::RobotModel& model,
                                       const control::KinematicsWorkspace& ws);

// Left camera pose in B for the kinematics in `ws` (a moving head passes this to
// StereoRenderer::Render each frame).
Eigen::Isometry3d HeadCameraPose(const control::RobotModel& model,
                                 const control::KinematicsWorkspace& ws);

// Every primitive of the robot's segments in B, except the segments named in `exclude`
// (by default the head, which the cameras sit inside). Hands are dark, the rest white, as
// ASIMO's covers.
std::vector<Occluder> RobotOccluders(const control::RobotModel& model,
                                     const control::KinematicsWorkspace& ws,
                                     const std::vector<std::string>& exclude = {"head"});

}  // namespace pointguard::robot_sim
