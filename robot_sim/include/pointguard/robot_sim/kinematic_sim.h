#pragma once
// The kinematic humanoid simulator: integrates joint velocities at the control period and
// enforces the model's velocity and position limits, counting every time it had to.
//
// A perfect velocity-controlled robot, as the paper's experiments assume (the ASIMO joint
// servos track the commanded velocities): q(t + dt) = q(t) + dt clamp(qdot). The heel DOFs are
// set by the walking pattern (SetJoint), not integrated from the controller.
// Allocation-free after construction; never throws after construction.

#include <Eigen/Core>
#include <cstdint>

#include "pointguard/control/robot_model.h"

namespace pointguard::robot_sim {

// Invariant: after every Integrate, q is finite and inside the position limits.
struct SimCounters {
  std::int64_t velocity_clamps = 0;  // joint-ticks whose |qdot| exceeded its limit
  std::int64_t position_clamps = 0;  // joint-ticks whose q left its range (a limit violation)
  std::int64_t non_finite = 0;       // joint-ticks whose qdot was NaN or inf (treated as 0)
};

class KinematicSim {
 public:
  // Starts at the model's rest configuration. dt in s, > 0.
  KinematicSim(const control::RobotModel& model, double dt = 0.005);

  // Sets q (clamped into the limits; a clamp here is not counted: it is set-up).
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q);
  // Advances one period with joint velocities qdot (size N).
  void Integrate(const Eigen::Ref<const Eigen::VectorXd>& qdot);
  // Sets one joint directly (walking sets the heel); clamped and counted like Integrate.
  void SetJoint(int j, double value);

  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qdot() const { return qdot_; }  // as applied in the last Integrate
  double dt() const { return dt_; }
  std::int64_t tick() const { return tick_; }
  std::int64_t time_ns() const { return tick_ * dt_ns_; }
  const SimCounters& counters() const { return counters_; }

 private:
  const control::RobotModel& model_;
  double dt_;
  std::int64_t dt_ns_;
  std::int64_t tick_ = 0;
  Eigen::VectorXd q_;
  Eigen::VectorXd qdot_;
  SimCounters counters_;
};

}  // namespace pointguard::robot_sim
