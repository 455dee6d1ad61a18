#pragma once
// The reference a hand follows towards its target (paper Sec. IV-A: "if a new target is
// commanded a linear trajectory between the current and the new target is generated").
//
// A new goal starts a straight line from where the hand is now. Along it the reference moves
// with a bounded speed and acceleration (a trapezoidal profile that brakes to stop on the
// goal; the tick that lands on it may stop from up to twice a dt), so neither the task velocity nor the joint velocities jump when a target arrives.
// A goal that arrives while the reference is moving keeps the current speed along the new
// line (bounded), so targets updated at 10 Hz give a smooth pursuit rather than a stutter.
// Allocation-free and exception-free.

#include <Eigen/Core>

namespace pointguard::control {

class TargetTrajectory {
 public:
  // max_speed in m/s, max_acceleration in m/s^2, both > 0.
  TargetTrajectory(double max_speed = 0.4, double max_acceleration = 2.0)
      : max_speed_(max_speed), max_acceleration_(max_acceleration) {}

  // Starts a line from p_start (the hand now) to p_goal.
  void Start(const Eigen::Vector3d& p_start, const Eigen::Vector3d& p_goal);
  // Holds the reference at p (no target yet): the hand keeps its place.
  void Hold(const Eigen::Vector3d& p);
  // Advances the reference by dt seconds.
  void Advance(double dt);

  const Eigen::Vector3d& position() const { return p_ref_; }  // m, in W
  Eigen::Vector3d velocity() const { return speed_ * direction_; }  // m/s, in W
  const Eigen::Vector3d& goal() const { return p_goal_; }
  bool arrived() const { return s_ >= length_; }

 private:
  double max_speed_;
  double max_acceleration_;
  Eigen::Vector3d p_start_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_goal_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_ = Eigen::Vector3d::Zero();  // unit, or zero when length is 0
  double length_ = 0.0;  // m
  double s_ = 0.0;       // m, arc length travelled
  double speed_ = 0.0;   // m/s
};

}  // namespace pointguard::control
