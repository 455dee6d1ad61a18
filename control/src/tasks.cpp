#include "pointguard/control/tasks.h"

#include <cmath>

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

// Scales v so that its norm is at most `limit`.
template <typename V>
void Saturate(V& v, double limit) {
  const double norm = v.norm();
  if (norm > limit) v *= limit / norm;
}

}  // namespace

template <int Rows>
void PointTaskRows(const RobotModel& model, const KinematicsWorkspace& ws, int link, const Vector3d& p_WP,
                   const Vector3d& p_W_goal, const Vector3d* v_W_goal, const JointVector& controlled,
                   double task_gain, double max_task_speed, PointJacobianBuffer& J_point, int row,
                   TaskSpace<Rows>& task) {
  PointJacobian(model, ws, link, p_WP, J_point);
  task.J.template middleRows<3>(row).noalias() = J_point * controlled.asDiagonal();
  Vector3d feedback = task_gain * (p_W_goal - p_WP);
  Saturate(feedback, max_task_speed);
  task.e.template segment<3>(row) = feedback / task_gain;
  if (v_W_goal != nullptr) {
    task.rdot.template segment<3>(row) = *v_W_goal + feedback;
  } else {
    task.rdot.template segment<3>(row) = feedback;
  }
}

template <int Rows>
double GazeTaskRows(const RobotModel& model, const KinematicsWorkspace& ws, const BodyPoint& camera,
                    const Vector3d& a_L, const Vector3d& b1_L, const Vector3d& b2_L, const Vector3d& p_W_gaze,
                    const JointVector& controlled, double gaze_gain, PointJacobianBuffer& J_point,
                    PointJacobianBuffer& J_omega, int row, TaskSpace<Rows>& task) {
  const auto mask = controlled.asDiagonal();
  const Vector3d p_WC = ws.PointInWorld(camera);
  const Eigen::Matrix3d R_WL = ws.X_WL(camera.link).linear();
  const Vector3d a = R_WL * a_L;
  const Vector3d b1 = R_WL * b1_L;
  const Vector3d b2 = R_WL * b2_L;
  const Vector3d line = p_W_gaze - p_WC;
  const double rho = line.norm();
  if (rho < 0.05) {  // the gaze point is at the camera: no direction to aim at
    task.J.template middleRows<2>(row).setZero();
    task.e.template segment<2>(row).setZero();
    task.rdot.template segment<2>(row).setZero();
    return 0.0;
  }
  const Vector3d u = line / rho;
  Vector3d c = a.cross(u);
  if (a.dot(u) < 0.0) c = c.norm() > 1e-9 ? Vector3d(c.normalized()) : b1;  // more than 90 deg off
  const double error_rad = std::atan2(a.cross(u).norm(), a.dot(u));
  // The line of sight also turns when the camera translates: d(c)/dt ~ (omega + u x v_C / rho).
  J_omega.setZero();
  for (const int j : model.support(camera.link)) {
    if (model.joint(j).type == JointType::kRevolute) J_omega.col(j) = ws.axis_W(j);
  }
  PointJacobian(model, ws, camera.link, p_WC, J_point);
  for (int j = 0; j < model.num_joints(); ++j) J_omega.col(j) += u.cross(J_point.col(j)) / rho;
  task.J.row(row).noalias() = b1.transpose() * J_omega * mask;
  task.J.row(row + 1).noalias() = b2.transpose() * J_omega * mask;
  Eigen::Vector2d e_gaze(b1.dot(c), b2.dot(c));
  task.e.template segment<2>(row) = e_gaze;
  Eigen::Vector2d gaze_rate = gaze_gain * e_gaze;
  Saturate(gaze_rate, 2.0);  // rad/s: about a head joint's speed limit
  task.rdot.template segment<2>(row) = gaze_rate;
  return error_rad;
}

template void PointTaskRows<6>(const RobotModel&, const KinematicsWorkspace&, int, const Vector3d&, const Vector3d&,
                               const Vector3d*, const JointVector&, double, double, PointJacobianBuffer&, int,
                               TaskSpace<6>&);
template void PointTaskRows<8>(const RobotModel&, const KinematicsWorkspace&, int, const Vector3d&, const Vector3d&,
                               const Vector3d*, const JointVector&, double, double, PointJacobianBuffer&, int,
                               TaskSpace<8>&);
template double GazeTaskRows<8>(const RobotModel&, const KinematicsWorkspace&, const BodyPoint&, const Vector3d&,
                                const Vector3d&, const Vector3d&, const Vector3d&, const JointVector&, double,
                                PointJacobianBuffer&, PointJacobianBuffer&, int, TaskSpace<8>&);

}  // namespace pointguard::control
