#pragma once
// Forward kinematics and Jacobians of a RobotModel (Model/Workspace split, as Pinocchio's
// Model/Data): the workspace is sized once from the model, then ForwardKinematics and the
// Jacobian functions allocate nothing and never throw (sizes are asserted).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "pointguard/control/robot_model.h"

namespace pointguard::control {

// Every link frame in W (and in B on demand), with each joint's axis and origin in W, for one q.
class KinematicsWorkspace {
 public:
  explicit KinematicsWorkspace(const RobotModel& model);

  const Eigen::VectorXd& q() const { return q_; }
  // Pose of link `link` in W; the identity for kWorld.
  const Eigen::Isometry3d& X_WL(int link) const {
    return link == kWorld ? identity_ : X_WL_[static_cast<size_t>(link)];
  }
  // Pose of link `link` in the heel frame B; X_BW for kWorld. Composed on demand: the
  // control step needs few of them, FK would spend a product per link on all.
  Eigen::Isometry3d X_BL(int link) const { return X_BW_ * X_WL(link); }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }
  const Eigen::Isometry3d& X_BW() const { return X_BW_; }
  // Joint j's axis (unit) and a point on it (its frame origin), in W.
  const Eigen::Vector3d& axis_W(int j) const { return axis_W_[static_cast<size_t>(j)]; }
  const Eigen::Vector3d& origin_W(int j) const { return origin_W_[static_cast<size_t>(j)]; }
  // A body-fixed point given in its link frame, expressed in W.
  Eigen::Vector3d PointInWorld(int link, const Eigen::Vector3d& p_LP) const { return X_WL(link) * p_LP; }
  Eigen::Vector3d PointInWorld(const BodyPoint& point) const { return PointInWorld(point.link, point.p_LP); }

 private:
  friend void ForwardKinematics(const RobotModel&, const Eigen::Ref<const Eigen::VectorXd>&,
                                KinematicsWorkspace&);
  Eigen::VectorXd q_;
  std::vector<Eigen::Isometry3d> X_WL_;
  std::vector<Eigen::Vector3d> axis_W_;
  std::vector<Eigen::Vector3d> origin_W_;
  Eigen::Isometry3d X_WB_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_BW_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d identity_ = Eigen::Isometry3d::Identity();
};

// Fills `ws` for configuration q (size N).
void ForwardKinematics(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                       KinematicsWorkspace& ws);

// J_WP (3 x N): p_WP-dot = J_WP q-dot for the point P fixed to `link` that is at p_WP now.
// Columns of joints that do not move the link are zero; all zero for kWorld.
void PointJacobian(const RobotModel& model, const KinematicsWorkspace& ws, int link,
                   const Eigen::Vector3d& p_WP, Eigen::Ref<Eigen::Matrix3Xd> J_WP);

// The 1-row relative normal Jacobian of the paper, J_y = n^T (J_A - J_B), restricted to the
// joint columns `joints` (J_y has joints.size() entries): d-dot = J_y q-dot[joints] for the
// distance along nhat_BA_W between point A (fixed to link_a, at p_WA) and point B (fixed to
// link_b, at p_WB). Both points move when both links depend on the joints.
void RelativeNormalJacobian(const RobotModel& model, const KinematicsWorkspace& ws, int link_a,
                            const Eigen::Vector3d& p_WA, int link_b, const Eigen::Vector3d& p_WB,
                            const Eigen::Vector3d& nhat_BA_W, std::span<const int> joints,
                            Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> J_y);

}  // namespace pointguard::control
