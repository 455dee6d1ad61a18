#pragma once
// The task space of the whole-body motion (paper Eq. 8): a position task per hand and, when
// the robot has gaze joints, a 2-DOF gaze task turning the camera's optical axis.

#include <Eigen/Core>

#include "pointguard/control/kinematics.h"
#include "pointguard/control/pseudo_inverse.h"

namespace pointguard::control {

using PointJacobianBuffer = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;

// Rows task rows: the Jacobian J (over the controlled joints), the error e (m, rad), the
// commanded task velocity rdot, the weight W_t of each row in xi_t (Eq. 5) and the inverse.
template <int Rows>
struct TaskSpace {
  using Vector = Eigen::Matrix<double, Rows, 1>;
  RowsJacobian<Rows> J;
  Vector e = Vector::Zero();
  Vector rdot = Vector::Zero();
  Vector W_t = Vector::Ones();
  SelectivelyDampedInverse<Rows> inverse;
};

// Rows [row, row + 3): point P of `link`, at p_WP, follows p_W_goal with the saturated feedback
// task_gain (p_W_goal - p_WP) plus the feed-forward velocity v_W_goal.
template <int Rows>
void PointTaskRows(const RobotModel& model, const KinematicsWorkspace& ws, int link, const Eigen::Vector3d& p_WP,
                   const Eigen::Vector3d& p_W_goal, const Eigen::Vector3d* v_W_goal, const JointVector& controlled,
                   double task_gain, double max_task_speed, PointJacobianBuffer& J_point, int row,
                   TaskSpace<Rows>& task);

// Rows [row, row + 2): turn the optical axis a (a_L in the camera's link) towards the gaze
// point. The error c = a x u (u the unit direction to the point) on b1, b2 (unit, perpendicular
// to a) is the 2-DOF task. Returns the angle between a and u (0 with zero rows when the point
// is at the camera).
template <int Rows>
double GazeTaskRows(const RobotModel& model, const KinematicsWorkspace& ws, const BodyPoint& camera,
                    const Eigen::Vector3d& a_L, const Eigen::Vector3d& b1_L, const Eigen::Vector3d& b2_L,
                    const Eigen::Vector3d& p_W_gaze, const JointVector& controlled, double gaze_gain,
                    PointJacobianBuffer& J_point, PointJacobianBuffer& J_omega, int row, TaskSpace<Rows>& task);

extern template void PointTaskRows<6>(const RobotModel&, const KinematicsWorkspace&, int, const Eigen::Vector3d&,
                                      const Eigen::Vector3d&, const Eigen::Vector3d*, const JointVector&, double,
                                      double, PointJacobianBuffer&, int, TaskSpace<6>&);
extern template void PointTaskRows<8>(const RobotModel&, const KinematicsWorkspace&, int, const Eigen::Vector3d&,
                                      const Eigen::Vector3d&, const Eigen::Vector3d*, const JointVector&, double,
                                      double, PointJacobianBuffer&, int, TaskSpace<8>&);
extern template double GazeTaskRows<8>(const RobotModel&, const KinematicsWorkspace&, const BodyPoint&,
                                       const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&,
                                       const Eigen::Vector3d&, const JointVector&, double, PointJacobianBuffer&,
                                       PointJacobianBuffer&, int, TaskSpace<8>&);

}  // namespace pointguard::control
