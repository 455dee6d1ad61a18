#include "pointguard/control/kinematics.h"

#include <cassert>
#include <cmath>

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

// Velocity of the point at p_WP due to unit speed of joint j.
Vector3d JointColumn(const RobotModel& model, const KinematicsWorkspace& ws, int j, const Vector3d& p_WP) {
  const Vector3d& axis = ws.axis_W(j);
  if (model.joint(j).type == JointType::kPrismatic) return axis;
  return axis.cross(p_WP - ws.origin_W(j));
}

// Rotation by angle q about the unit axis u (Rodrigues: c I + s [u]x + (1 - c) u u^T).
Eigen::Matrix3d AxisRotation(const Vector3d& u, double q) {
  const double c = std::cos(q), s = std::sin(q), t = 1.0 - c;
  Eigen::Matrix3d R;
  R << t * u.x() * u.x() + c, t * u.x() * u.y() - s * u.z(), t * u.x() * u.z() + s * u.y(),
      t * u.x() * u.y() + s * u.z(), t * u.y() * u.y() + c, t * u.y() * u.z() - s * u.x(),
      t * u.x() * u.z() - s * u.y(), t * u.y() * u.z() + s * u.x(), t * u.z() * u.z() + c;
  return R;
}

// X_PJ = X_PJ0 * motion(q) as a rotation and a translation: the one joint-motion formula, used
// by ForwardKinematics (most of a step's kinematics cost) and JointTransform.
void JointMotion(const Joint& joint, double q, Eigen::Matrix3d& R_PJ, Vector3d& p_PJ) {
  p_PJ = joint.X_PJ0.translation();
  if (joint.type == JointType::kRevolute) {
    R_PJ.noalias() = joint.X_PJ0.linear() * AxisRotation(joint.axis, q);
  } else {
    R_PJ = joint.X_PJ0.linear();
    p_PJ.noalias() += R_PJ * (q * joint.axis);
  }
}

}  // namespace

Eigen::Isometry3d JointTransform(const Joint& joint, double q) {
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R_PJ;
  Vector3d p_PJ;
  JointMotion(joint, q, R_PJ, p_PJ);
  X_PJ.linear() = R_PJ;
  X_PJ.translation() = p_PJ;
  return X_PJ;
}

KinematicsWorkspace::KinematicsWorkspace(const RobotModel& model)
    : q_(model.rest_configuration()),
      X_WL_(static_cast<size_t>(model.num_joints()), Eigen::Isometry3d::Identity()),
      axis_W_(static_cast<size_t>(model.num_joints()), Vector3d::UnitZ()),
      origin_W_(static_cast<size_t>(model.num_joints()), Vector3d::Zero()) {
  ForwardKinematics(model, q_, *this);
}

void ForwardKinematics(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                       KinematicsWorkspace& ws) {
  assert(q.size() == model.num_joints());
  ws.q_ = q;
  for (const int j : model.topological_order()) {
    const Joint& joint = model.joint(j);
    const auto i = static_cast<size_t>(j);
    Eigen::Matrix3d R_PJ;
    Vector3d p_PJ;
    JointMotion(joint, q[j], R_PJ, p_PJ);
    Eigen::Isometry3d& X_WJ = ws.X_WL_[i];
    if (joint.parent == kWorld) {
      X_WJ.linear() = R_PJ;
      X_WJ.translation() = p_PJ;
    } else {
      const Eigen::Isometry3d& X_WP = ws.X_WL_[static_cast<size_t>(joint.parent)];
      X_WJ.linear().noalias() = X_WP.linear() * R_PJ;
      X_WJ.translation().noalias() = X_WP.linear() * p_PJ;
      X_WJ.translation() += X_WP.translation();
    }
    ws.axis_W_[i].noalias() = X_WJ.linear() * joint.axis;
    ws.origin_W_[i] = X_WJ.translation();
  }
  ws.X_WB_ = ws.X_WL(model.base_link());
  ws.X_BW_ = ws.X_WB_.inverse(Eigen::Isometry);
}

void PointJacobian(const RobotModel& model, const KinematicsWorkspace& ws, int link,
                   const Vector3d& p_WP, Eigen::Ref<Eigen::Matrix3Xd> J_WP) {
  assert(J_WP.cols() == model.num_joints());
  J_WP.setZero();
  for (const int j : model.support(link)) J_WP.col(j) = JointColumn(model, ws, j, p_WP);
}

void RelativeNormalJacobian(const RobotModel& model, const KinematicsWorkspace& ws, int link_a,
                            const Vector3d& p_WA, int link_b, const Vector3d& p_WB,
                            const Vector3d& nhat_BA_W, std::span<const int> joints,
                            Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> J_y) {
  assert(J_y.size() == static_cast<Eigen::Index>(joints.size()));
  for (size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    double value = 0.0;
    if (model.Moves(j, link_a)) value += nhat_BA_W.dot(JointColumn(model, ws, j, p_WA));
    if (model.Moves(j, link_b)) value -= nhat_BA_W.dot(JointColumn(model, ws, j, p_WB));
    J_y[static_cast<Eigen::Index>(k)] = value;
  }
}

}  // namespace pointguard::control
