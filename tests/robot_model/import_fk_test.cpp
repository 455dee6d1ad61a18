// The imported model's kinematics against urdfdom's own transforms: for random configurations,
// every URDF link's pose (its model link's FK times its merged offset) equals the product of
// the URDF joint origins and motions along its chain, to 1e-12.
#include <gtest/gtest.h>

#include <urdf_parser/urdf_parser.h>

#include <random>

#include "pointguard/control/kinematics.h"
#include "pointguard/robot_model/srdf.h"
#include "talos_fixture.h"

namespace pointguard::robot_model {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

Isometry3d Pose(const urdf::Pose& p) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  X.translation() = Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

Isometry3d Motion(const urdf::Joint& j, double q) {
  Isometry3d X = Isometry3d::Identity();
  const Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) X.linear() = Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
  if (j.type == urdf::Joint::PRISMATIC) X.translation() = q * axis.normalized();
  return X;
}

TEST(ImportFk, EveryTalosLinkMatchesUrdfdomForRandomConfigurations) {
  const ImportedRobot& talos = testing::Talos();
  const control::RobotModel model(talos.description);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(testing::TalosUrdf().string());
  ASSERT_TRUE(urdf);
  const Srdf srdf = ReadSrdf(testing::TalosSrdf());
  const auto& rest = srdf.group_states.at("half_sitting");

  std::mt19937_64 rng(7);
  control::KinematicsWorkspace ws(model);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q = model.rest_configuration();
    for (int j = 0; j < model.num_joints(); ++j) {
      const control::Joint& joint = model.joint(j);
      const double lo = joint.group == "heel" ? -2.0 : joint.lower, hi = joint.group == "heel" ? 2.0 : joint.upper;
      q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    control::ForwardKinematics(model, q, ws);
    // B in W from the heel joints: x, y, then yaw, at the base height.
    Isometry3d X_WB = Isometry3d::Identity();
    X_WB.translation() = Vector3d(q[0], q[1], talos.report.base_height);
    X_WB.linear() = Eigen::AngleAxisd(q[2], Vector3d::UnitZ()).toRotationMatrix();
    for (const LinkFrame& frame : talos.report.link_frames) {
      Isometry3d X_BL = Isometry3d::Identity();
      for (urdf::LinkConstSharedPtr link = urdf->getLink(frame.link); link->parent_joint; link = link->getParent()) {
        const urdf::Joint& joint = *link->parent_joint;
        double value = 0.0;
        if (const int j = model.FindJoint(joint.name); j >= 0) {
          value = q[j];
        } else if (const auto it = rest.find(joint.name); it != rest.end()) {
          value = it->second[0];  // a locked joint, held at rest
        }
        X_BL = Pose(joint.parent_to_joint_origin_transform) * Motion(joint, value) * X_BL;
      }
      const Isometry3d expected = X_WB * X_BL;
      const Isometry3d actual = ws.X_WL(model.JointIndex(frame.control_link)) * frame.X_CL;
      const double error = (expected.matrix() - actual.matrix()).cwiseAbs().maxCoeff();
      worst = std::max(worst, error);
      ASSERT_LT(error, 1e-12) << "link " << frame.link << " (model link " << frame.control_link << "), trial " << trial;
    }
  }
  RecordProperty("worst_error", std::to_string(worst));
}

TEST(ImportFk, TalosHasTheExpectedJointsAndGroups) {
  const control::RobotModel model(testing::Talos().description);
  // 3 heel + torso 2 + arms 7 + 7 + head 2: legs and grippers are locked.
  EXPECT_EQ(model.num_joints(), 21);
  EXPECT_EQ(model.GroupJoints("heel").size(), 3u);
  EXPECT_EQ(model.GroupJoints("torso").size(), 2u);
  EXPECT_EQ(model.GroupJoints("head").size(), 2u);
  EXPECT_EQ(model.GroupJoints("right_arm").size(), 7u);
  EXPECT_EQ(model.GroupJoints("left_arm").size(), 7u);
  EXPECT_EQ(model.avoidance_joints().size(), 8u);
  EXPECT_EQ(model.joint(model.base_link()).name, "heel_yaw");
  EXPECT_EQ(model.joint(model.upper_body_link()).name, "torso_2_joint");
  for (const char* point : {"r_hand_tip", "l_hand_tip", "camera"}) EXPECT_GE(model.FindPoint(point), 0) << point;
  // Joint speeds are capped at the native model's (arm 2.5, torso 0.5, head 2.0 rad/s).
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("arm_right_3_joint")).velocity, 2.5);   // URDF 4.58
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("arm_right_6_joint")).velocity, 1.76);  // below the cap
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("torso_1_joint")).velocity, 0.5);       // URDF 5.4
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("head_1_joint")).velocity, 1.0);        // URDF 1.0
  // Rest: half_sitting, the base 1.019 m above the floor (the SRDF root_joint).
  EXPECT_DOUBLE_EQ(model.rest_configuration()[model.JointIndex("arm_left_4_joint")], -0.525366);
  EXPECT_DOUBLE_EQ(testing::Talos().report.base_height, 1.01927);
}

}  // namespace
}  // namespace pointguard::robot_model
