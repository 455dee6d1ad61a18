#pragma once
// The joint-centre gradient of the whole-body motion (paper Eq. 10-12) and the joint-limit
// mobility that keeps the task away from the limits.

#include "pointguard/control/pseudo_inverse.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::control {

// Eq. 11-12 with W_jc = I: xi_jc = -alpha_jc (q - q_centre) on the controlled joints (1/s).
void JointCentreGradient(const JointVector& q, const JointVector& q_centre, const JointVector& controlled,
                         double alpha_jc, JointVector& xi_jc);

// Weighted least norm (Chan & Dubey 1995): mobility_j = base_j / (1 + |dH/dq_j|) with the
// limit potential H = sum (u - l)^2 / (4 (u - q)(q - l)), so a joint nearing a limit drops out
// of the task instead of being clamped afterwards (which would bend the task's path).
void JointLimitMobility(const RobotModel& model, const JointVector& q, const JointVector& base_mobility,
                        JointVector& mobility);

}  // namespace pointguard::control
