#pragma once
// The qp mode's objective: the formulation of Drake's DifferentialInverseKinematics, OpenSoT
// and TSID instead of the paper's blend. The tasks are a weighted least-squares objective and
// collision avoidance is nothing but the constraints the safety filter already states:
//
//   minimise   sum_i w_i (J_i qdot - rdot_i)^2 + sum_j g_j [mu^2 (qdot_j - xi_j)^2 / m_j
//                                                     + s (qdot_j - qdot_prev,j)^2]
//   subject to velocity limits and joint-limit dampers (a box), one velocity damper per near pair
//
// mu (qp_damping, m/rad) plays the task inverse's damping: it bounds qdot at a singularity, and
// among the velocities that do the tasks equally well it prefers the one nearest xi (the
// joint-centre and collision gradients of Eq. 12-13) in the mobility metric m (the W^-1 of
// Eq. 8), as the paper's nullspace term does. A hand stopped by a damper still slides along the
// body, and a joint at its limit hands its share to the others, which is what the blend cannot.
// s (qp_smoothing) ties qdot to the last tick's: the optimum jumps when a damper or bound enters
// or leaves the active set, and 0.02 cut the scenarios' peak joint accelerations by 1.3-5x
// (docs/controller.md) for 0.2 points of reaching success.
// w and g weigh the gaze against the hands: w_i = g_j = qp_gaze_weight on the gaze rows and the
// gaze joints, 1 elsewhere. The gaze joints serve the gaze alone, so scaling their damping with
// the gaze rows leaves the gaze tracking as it was wherever the head can turn; what the weight
// changes is the pull of the gaze on the joints it shares with the hands (the torso). With
// equal weights a camera looking down at goals near the body bent the torso to its limits and
// the hands stopped short (reach success 88 % against 97 %, docs/reaching.md).

#include <algorithm>

#include "pointguard/control/dense_qp.h"
#include "pointguard/control/tasks.h"

namespace pointguard::control {

// H and c of 1/2 qdot^T H qdot + c^T qdot for the objective above (its half). Joints with
// controlled_j = 0 get H_jj = 1, c_j = 0 and no coupling: their bounds hold them at 0.
template <int Rows>
void TaskQpObjective(const TaskSpace<Rows>& task, const typename TaskSpace<Rows>::Vector& row_weight,
                     const JointVector& joint_weight, const JointVector& mobility, const JointVector& controlled,
                     const JointVector& xi, double qp_damping, const JointVector& qdot_previous, double smoothing,
                     DenseQp::Matrix& H, JointVector& c) {
  const Eigen::Index n = task.J.cols();
  const RowsJacobian<Rows> WJ = row_weight.asDiagonal() * task.J;
  H.noalias() = task.J.transpose() * WJ;
  c.noalias() = -(WJ.transpose() * task.rdot);
  const double mu2 = qp_damping * qp_damping;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (controlled[j] == 0.0) {
      H.row(j).setZero();
      H.col(j).setZero();
      H(j, j) = 1.0;
      c[j] = 0.0;
      continue;
    }
    const double weight = joint_weight[j] * mu2 / std::max(mobility[j], 1e-9);  // a zero mobility freezes the joint
    const double tie = joint_weight[j] * smoothing;
    H(j, j) += weight + tie;
    c[j] -= weight * xi[j] + tie * qdot_previous[j];
  }
}

}  // namespace pointguard::control
