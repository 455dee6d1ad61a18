#pragma once
// How the two hand-held targets move in front of the robot in the synthetic datasets
// (`pointguard generate SCENARIO`). Positions are in B; each tag faces the camera (its -z
// towards the camera centre, its x along the image's right) with a tilt that varies.
//
//   arc          both targets move counter-clockwise on arcs, seen from the robot, until
//                they cross (paper Fig. 10 (a)-(c)); 0.5-0.9 m from the cameras
//   static       both targets still
//   random_walk  bounded random walks (Ornstein-Uhlenbeck) in position and tilt
//   fast         Lissajous motion at up to about 1.2 m/s and 3 rad/s
//   occluded     the right-hand target sweeps sideways behind the robot's raised right hand
//                (the posture in kOccludedPosture), the left one stays still
//   step_away    a pair held side by side, 0.24 m apart, on the cameras' line of sight, stepping
//                away from 1 m to 3 m in nine 0.25 m steps (each held duration / 9, moved in
//                0.2 s), with a small hand sway and a tilt drawn from the seed
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/control/robot_model.h"

namespace pointguard::robot_sim {

// Joint values [rad] (over the model's rest configuration) for the robot while a dataset is
// generated: the head tilted down 0.35 rad to look at the workspace in front of the chest.
inline constexpr std::array<std::pair<std::string_view, double>, 1> kGeneratePosture{{
    {"head_tilt", 0.35}}};
// The occluded scenario adds a right arm reaching forward towards the image centre.
inline constexpr std::array<std::pair<std::string_view, double>, 4> kOccludedPosture{{
    {"head_tilt", 0.35}, {"r_shoulder_pitch", -1.2}, {"r_shoulder_roll", 0.35}, {"r_elbow", -0.3}}};

// The model's rest configuration with `joints` (name, value [rad]) set, e.g. kGeneratePosture.
template <std::size_t N>
Eigen::VectorXd RestWith(const control::RobotModel& model,
                         const std::array<std::pair<std::string_view, double>, N>& joints) {
  Eigen::VectorXd q = model.rest_configuration();
  for (const auto& [joint, value] : joints) q[model.JointIndex(joint)] = value;
  return q;
}

// The posture while a dataset is generated or the loop runs, for any model: kGeneratePosture
// where the model has its joints (the native humanoid), otherwise the rest configuration with
// the gaze joint whose axis is closest to B's y tilted 0.35 rad down (clamped into its limits);
// the rest configuration without gaze joints.
Eigen::VectorXd GeneratePosture(const control::RobotModel& model);

class TargetMotion {
 public:
  static const std::vector<std::string>& Names();

  // p_BC: the camera (midpoint) position the tags turn to; p_B_occluder: for `occluded`, a
  // point on the occluding hand, whose line of sight the target crosses; zhat_BC: for
  // `step_away`, the cameras' viewing direction (unit, in B). Throws std::invalid_argument
  // naming the scenario when it is unknown, or a non-positive duration.
  TargetMotion(std::string_view scenario, std::uint64_t seed, double duration_s,
               const Eigen::Vector3d& p_BC, const Eigen::Vector3d& p_B_occluder = Eigen::Vector3d::Zero(),
               const Eigen::Vector3d& zhat_BC = Eigen::Vector3d::UnitX());

  // step_away: the distance from the cameras [m] the pair is held at, at t [s].
  static double StepAwayDistance(double t_s, double duration_s);

  const std::string& name() const { return name_; }
  double duration_s() const { return duration_s_; }
  // X_BT of the right-hand target [0] and the left-hand target [1] at time t [s], t in
  // [0, duration]; deterministic for the constructor's arguments.
  std::array<Eigen::Isometry3d, 2> Poses(double t_s) const;

 private:
  struct Pose {
    Eigen::Vector3d p_BT;
    Eigen::Vector3d tilt;  // rotation vector applied in the facing frame [rad]
  };
  std::array<Pose, 2> At(double t_s) const;
  Eigen::Isometry3d Facing(const Pose& pose) const;

  std::string name_;
  double duration_s_;
  Eigen::Vector3d p_BC_, p_B_occluder_, zhat_BC_;
  std::array<Eigen::Vector3d, 2> sway_phase_, tilt_;  // step_away, from the seed
  // random_walk: the walk sampled every kWalkStepS, interpolated linearly.
  std::vector<std::array<Pose, 2>> walk_;
};

}  // namespace pointguard::robot_sim
