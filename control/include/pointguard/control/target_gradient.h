#pragma once
// The target gradient that collision avoidance follows in its nullspace (paper Eq. 5-7).

#include "pointguard/control/tasks.h"

namespace pointguard::control {

// xi_t = -alpha_t W^-1 J^T W_t (r - r_t), written with e = r_t - r (the saturated task error).
// The gradient is taken in the whole-body motion's joint metric W^-1 = mobility, so that the
// torso's large prismatic columns do not drive it into its limits.
template <int Rows>
void TargetGradient(const TaskSpace<Rows>& task, double alpha_t, const JointVector& mobility, JointVector& xi_t) {
  const Eigen::Matrix<double, Rows, 1> weighted = task.e.cwiseProduct(task.W_t);
  xi_t.noalias() = alpha_t * mobility.cwiseProduct(task.J.transpose() * weighted);
}

}  // namespace pointguard::control
