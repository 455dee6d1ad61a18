#pragma once
// Pointing at a target beyond the arm's reach (paper experiments 6 and 8 point at cards a metre
// and more away).
//
// The pointing error of a hand is the angle at its shoulder between the hand tip and the
// target. The arm is a pointer pivoting at the shoulder: the angle is zero exactly when the
// tip lies on the shoulder-target ray, whatever the target's distance, and it is what a person
// reads as "points at". The angle at the eye would instead reward a hand that covers the
// target in the camera's view, which occlusion avoidance forbids.
//
// A pointing goal puts the tip on that ray, `reach` metres from the shoulder, for a target
// farther than `reach`: the arm extends towards the target instead of ending at the nearest
// point of a reach that fails. Nearer targets stay reaching goals.

#include <Eigen/Core>
#include <cmath>
#include <span>

#include "pointguard/control/robot_model.h"

namespace pointguard::control {

// The shoulder of an end-effector: the root-most limb joint on the tip's chain (its link
// origin is the pivot), and the arm's length, the sum of the distances between consecutive
// joint origins from it to the tip (configuration-independent for revolute joints: each origin
// is fixed in its parent's link). shoulder_link stays kWorld when the tip's chain has no limb
// joint: such an end-effector cannot point.
struct Arm {
  int shoulder_link = kWorld;
  double length_m = 0.0;
};
Arm ArmOf(const RobotModel& model, const EndEffector& end_effector);

// The angle [rad, in [0, pi]] at p_shoulder between p_hand and p_target; 0 when either
// coincides with the shoulder.
inline double PointingErrorRad(const Eigen::Vector3d& p_shoulder, const Eigen::Vector3d& p_hand,
                               const Eigen::Vector3d& p_target) {
  const Eigen::Vector3d a = p_hand - p_shoulder;
  const Eigen::Vector3d b = p_target - p_shoulder;
  // atan2 of |a x b| and a.b keeps small angles exact, unlike acos of the normalised dot.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The goal for `p_target`: itself within `reach` of the shoulder, else the point on the
// shoulder-target ray at `reach`. Returns whether it is a pointing goal.
inline bool PointingGoal(const Eigen::Vector3d& p_shoulder, const Eigen::Vector3d& p_target, double reach,
                         Eigen::Vector3d& p_goal) {
  const Eigen::Vector3d ray = p_target - p_shoulder;
  const double distance = ray.norm();
  if (!(distance > reach)) {
    p_goal = p_target;
    return false;
  }
  p_goal = p_shoulder + ray * (reach / distance);
  return true;
}

}  // namespace pointguard::control
