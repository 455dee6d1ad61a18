#include "pointguard/robot_sim/kinematic_sim.h"

#include <cmath>
#include <stdexcept>

namespace pointguard::robot_sim {

KinematicSim::KinematicSim(const control::RobotModel& model, double dt)
    : model_(model),
      dt_(dt),
      dt_ns_(static_cast<std::int64_t>(std::llround(dt * 1e9))),
      q_(model.rest_configuration()),
      qdot_(Eigen::VectorXd::Zero(model.num_joints())) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("kinematic sim: dt must be positive");
}

void KinematicSim::Reset(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != q_.size() || !q.allFinite()) throw std::invalid_argument("kinematic sim: bad initial configuration");
  q_ = q.cwiseMax(model_.lower_limits()).cwiseMin(model_.upper_limits());
  qdot_.setZero();
  tick_ = 0;
  counters_ = SimCounters{};
}

void KinematicSim::Integrate(const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  for (Eigen::Index j = 0; j < q_.size(); ++j) {
    double v = j < qdot.size() ? qdot[j] : 0.0;
    if (!std::isfinite(v)) {
      ++counters_.non_finite;
      v = 0.0;
    }
    const double limit = model_.velocity_limits()[j];
    if (std::abs(v) > limit) {
      ++counters_.velocity_clamps;
      v = std::copysign(limit, v);
    }
    qdot_[j] = v;
    SetJoint(static_cast<int>(j), q_[j] + dt_ * v);
  }
  ++tick_;
}

void KinematicSim::SetJoint(int j, double value) {
  const double lower = model_.lower_limits()[j];
  const double upper = model_.upper_limits()[j];
  if (!std::isfinite(value)) {
    ++counters_.non_finite;
    return;
  }
  if (value < lower || value > upper) {
    ++counters_.position_clamps;
    value = value < lower ? lower : upper;
  }
  q_[j] = value;
}

}  // namespace pointguard::robot_sim
