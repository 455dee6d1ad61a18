#include "pointguard/control/kinematics.h"

#include <cassert>

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

// Velocity of the point at p_WP due to unit speed of joint j.
Vector3d JointColumn(const RobotModel& model, const KinematicsWorkspace& ws, int j, const Vector3d& p_WP) {
  const Vector3d& axis = ws.axis_W(j);
  if (model.joint(j).type == JointType::kPrismatic) return axis;
  return axis.cross(p_WP - ws.origin_W(j));
}

}  // namespace

KinematicsWorkspace::KinematicsWorkspace(const RobotModel& model)
    : q_(model.rest_configuration()),
      X_WL_(static_cast<size_t>(model.num_joints()), Eigen::Isometry3d::Identity()),
      X_BL_(static_cast<size_t>(model.num_joints()), Eigen::Isometry3d::Identity()),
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
    const Eigen::Isometry3d X_PJ = JointTransform(joint, q[j]);
    ws.X_WL_[i] = joint.parent == kWorld ? X_PJ : ws.X_WL_[static_cast<size_t>(joint.parent)] * X_PJ;
    ws.axis_W_[i] = ws.X_WL_[i].linear() * joint.axis;
    ws.origin_W_[i] = ws.X_WL_[i].translation();
  }
  ws.X_WB_ = ws.X_WL(model.base_link());
  ws.X_BW_ = ws.X_WB_.inverse(Eigen::Isometry);
  for (size_t i = 0; i < ws.X_WL_.size(); ++i) ws.X_BL_[i] = ws.X_BW_ * ws.X_WL_[i];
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
