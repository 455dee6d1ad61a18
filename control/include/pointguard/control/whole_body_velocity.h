#pragma once
// The whole-body motion velocity (paper Eq. 8-9).

#include "pointguard/control/tasks.h"

namespace pointguard::control {

// qdot_wbm = J# rdot + (I - J# J) xi, formed without N as J# (rdot - J xi) + xi, with J# the
// selectively damped inverse in the joint metric W^-1 = mobility. xi = xi_jc + xi_ca.
template <int Rows>
void WholeBodyVelocity(TaskSpace<Rows>& task, const JointVector& mobility, double damping_epsilon,
                       double max_damping, const JointVector& xi, JointVector& qdot_wbm) {
  task.inverse.Compute(task.J, mobility, damping_epsilon, max_damping);
  const Eigen::Matrix<double, Rows, 1> y = task.rdot - task.J * xi;
  task.inverse.Apply(y, qdot_wbm);
  qdot_wbm += xi;
}

}  // namespace pointguard::control
