#pragma once
// The world of a vision-in-the-loop run: two AprilTag cards moving in front of the robot
// (robot_sim::TargetMotion), a room, and the robot's own body, seen by the head cameras from
// the robot's current posture. Everything is rendered in W, so the room and the targets stay
// put while the robot walks; the arms are occluders, so the robot can hide its own targets.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Geometry>

#include "pointguard/app/pipeline/run_config.h"
#include "pointguard/calibration/camera_model.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/robot_sim/stereo_renderer.h"
#include "pointguard/robot_sim/target_motion.h"

namespace pointguard::app {

// What one rendered frame was. Invariant: hidden[i] == some eye saw target i kOccluded with a
// positive occluder_fraction (in view, and part of its black square behind the robot's body).
struct SimCapture {
  Eigen::Isometry3d X_WC0 = Eigen::Isometry3d::Identity();
  std::array<Eigen::Isometry3d, 2> X_WT;  // targets 0 (right hand's) and 1 (left hand's)
  std::array<bool, 2> hidden{};
  std::array<bool, 2> in_view{};          // both eyes see all four corners (occluded or not)
  std::array<bool, 2> visible{};          // both eyes see all of the black square
};

class SimWorld {
 public:
  // `motion`: a TargetMotion name. The targets turn to the cameras at posture q0. Throws
  // std::invalid_argument naming an unknown motion.
  SimWorld(const control::RobotModel& model, const SimSettings& settings, double rate_hz,
           const std::string& motion, const Eigen::VectorXd& q0);
  ~SimWorld();

  const calibration::StereoRig& rig() const { return rig_; }  // the head rig at q0, in B
  const datasets::TargetsDescription& targets() const { return targets_; }
  const robot_sim::RenderSettings& render_settings() const;
  // X_WT of both targets at t_s seconds into the run. Allocation-free.
  std::array<Eigen::Isometry3d, 2> TargetPoses(double t_s) const { return motion_->Poses(std::min(t_s, motion_->duration_s())); }

  // Renders the pair the head cameras see at t_s with the robot at q (frame.left/right).
  SimCapture Render(double t_s, const Eigen::VectorXd& q, std::uint64_t noise_seed, datasets::StereoFrame& frame);

 private:
  const control::RobotModel& model_;
  control::KinematicsWorkspace ws_;
  calibration::StereoRig rig_;
  datasets::TargetsDescription targets_;
  std::unique_ptr<robot_sim::TargetMotion> motion_;
  std::unique_ptr<robot_sim::StereoRenderer> renderer_;
  robot_sim::Scene scene_;
};

}  // namespace pointguard::app
