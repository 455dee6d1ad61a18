#include "pointguard/control/target_trajectory.h"

#include <algorithm>
#include <cmath>

namespace pointguard::control {

void TargetTrajectory::Start(const Eigen::Vector3d& p_start, const Eigen::Vector3d& p_goal) {
  p_start_ = p_start;
  p_goal_ = p_goal;
  p_ref_ = p_start;
  const Eigen::Vector3d delta = p_goal - p_start;
  length_ = delta.norm();
  s_ = 0.0;
  if (length_ > 1e-9) {
    // Keep the speed the reference had, but never more than it can brake from on the new line.
    direction_ = delta / length_;
    speed_ = std::min({speed_, max_speed_, std::sqrt(2.0 * max_acceleration_ * length_)});
  } else {
    direction_.setZero();
    speed_ = 0.0;
    length_ = 0.0;
  }
}

void TargetTrajectory::Hold(const Eigen::Vector3d& p) {
  p_start_ = p_goal_ = p_ref_ = p;
  direction_.setZero();
  length_ = s_ = speed_ = 0.0;
}

void TargetTrajectory::Advance(double dt) {
  if (s_ >= length_) {
    speed_ = 0.0;
    p_ref_ = p_goal_;
    return;
  }
  const double remaining = length_ - s_;
  // Accelerate, cruise, or brake so as to stop exactly on the goal. The braking speed is the
  // discrete one: v, v - a dt, v - 2 a dt, ... covers `remaining` in whole ticks, so that the
  // speed never drops by more than a dt per tick (sqrt(2 a s) would, slightly, at 200 Hz).
  const double a_dt = max_acceleration_ * dt;
  const double brake_speed = a_dt * (std::sqrt(0.25 + 2.0 * remaining / (a_dt * dt)) - 0.5);
  speed_ = std::min({speed_ + max_acceleration_ * dt, max_speed_, brake_speed});
  s_ = std::min(length_, s_ + speed_ * dt);
  p_ref_ = s_ >= length_ ? p_goal_ : Eigen::Vector3d(p_start_ + s_ * direction_);
  if (s_ >= length_) speed_ = 0.0;
}

}  // namespace pointguard::control
