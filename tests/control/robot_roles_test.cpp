// The controller reads the robot's roles from the model, not one humanoid's names: a second,
// small robot with a fixed base, no torso link, no neck and a 2-DOF wrist constructs and steps,
// and the native model declares the roles its groups used to imply.
#include <gtest/gtest.h>

#include <cmath>

#include "humanoid_fixture.h"
#include "pointguard/control/controller.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

JointDescription Revolute(const std::string& name, const std::string& parent, const Vector3d& axis,
                          const Vector3d& xyz, double lower, double upper, double rest, bool avoidance) {
  JointDescription j;
  j.name = name;
  j.parent = parent;
  j.axis = axis;
  j.origin_xyz = xyz;
  j.lower = lower;
  j.upper = upper;
  j.velocity = 2.0;
  j.rest = rest;
  j.role = JointRole::kLimb;
  j.avoidance = avoidance;
  return j;
}

SegmentDescription CapsuleSegment(const std::string& name, const std::string& parent, const Vector3d& a, const Vector3d& b,
                           double radius) {
  return {name, parent, {Primitive::MakeCapsule({a, b, radius})}};
}

// Two arms on a post fixed in the world: shoulder pitch and roll, elbow, a 2-DOF wrist; no base
// joints, no body joints, no neck and no camera.
RobotDescription TwoArmsOnAPost() {
  RobotDescription d;
  d.name = "two_arms_on_a_post";
  d.segments.push_back(CapsuleSegment("post", "", {0, 0, 0}, {0, 0, 0.5}, 0.08));
  for (const auto& [side, y] : {std::pair<std::string, double>{"r", -0.2}, {"l", 0.2}}) {
    d.joints.push_back(Revolute(side + "_pitch", "", {0, 1, 0}, {0, y, 0.5}, -2.5, 1.0, -0.3, true));
    d.joints.push_back(Revolute(side + "_roll", side + "_pitch", {1, 0, 0}, {0, 0, 0}, -1.5, 1.5, y < 0 ? -0.2 : 0.2, true));
    d.joints.push_back(Revolute(side + "_elbow", side + "_roll", {0, 1, 0}, {0, 0, -0.25}, -2.3, 0.0, -0.6, true));
    d.joints.push_back(Revolute(side + "_wrist_1", side + "_elbow", {0, 0, 1}, {0, 0, -0.22}, -1.5, 1.5, 0.0, false));
    d.joints.push_back(Revolute(side + "_wrist_2", side + "_wrist_1", {0, 1, 0}, {0, 0, 0}, -1.0, 1.0, 0.0, false));
    d.segments.push_back(CapsuleSegment(side + "_upper_arm", side + "_roll", {0, 0, -0.04}, {0, 0, -0.25}, 0.04));
    d.segments.push_back(CapsuleSegment(side + "_forearm", side + "_elbow", {0, 0, 0}, {0, 0, -0.22}, 0.035));
    d.segments.push_back(CapsuleSegment(side + "_hand", side + "_wrist_2", {0, 0, -0.02}, {0, 0, -0.08}, 0.03));
    d.points.push_back({side + "_tip", side + "_wrist_2", {0, 0, -0.11}});
  }
  for (const char* limb : {"r_forearm", "r_hand"}) {
    for (const char* other : {"post", "l_upper_arm", "l_forearm", "l_hand"}) d.pairs.emplace_back(limb, other);
  }
  for (const char* limb : {"l_forearm", "l_hand"}) {
    for (const char* other : {"post", "r_upper_arm"}) d.pairs.emplace_back(limb, other);
  }
  d.end_effectors = {{"right", "r_tip", {}}, {"left", "l_tip", {}}};
  return d;
}

TEST(RobotRoles, TheLimbComesFromTheTipsChainSoATwoJointWristKeepsTheForearm) {
  const RobotModel model(TwoArmsOnAPost());
  ASSERT_EQ(model.end_effectors().size(), 2u);
  const EndEffector& right = model.end_effectors()[0];
  ASSERT_EQ(right.limb_segments.size(), 2u);
  EXPECT_EQ(model.segments()[static_cast<size_t>(right.limb_segments[0])].name, "r_hand");
  EXPECT_EQ(model.segments()[static_cast<size_t>(right.limb_segments[1])].name, "r_forearm")
      << "the forearm sits two joints above the hand: the parent joint alone would miss it";
  EXPECT_EQ(right.limb_links.size(), 3u);  // wrist_2, wrist_1, elbow
  EXPECT_EQ(model.camera().point, -1);
  EXPECT_TRUE(model.RoleJoints(JointRole::kGaze).empty());
  EXPECT_TRUE(model.RoleJoints(JointRole::kBase).empty());
}

TEST(RobotRoles, ARobotWithoutBaseTorsoOrNeckStepsWithoutAGazeTask) {
  const RobotModel model(TwoArmsOnAPost());
  ControllerConfig config = ControllerConfig::FromModel(model);
  Controller controller(model, config);
  VectorXd q = model.rest_configuration();
  controller.SetTarget(Hand::kRight, Vector3d(0.35, 0.05, 0.45));  // across the post's front
  controller.SetTarget(Hand::kLeft, Vector3d(0.35, -0.05, 0.45));  // the arms must cross
  double min_d = 1.0;
  for (int tick = 0; tick < 600; ++tick) {
    const StepResult& r = controller.Step(q);
    ASSERT_EQ(r.status, StepStatus::kOk);
    ASSERT_TRUE(VectorXd(r.qdot).allFinite());
    EXPECT_EQ(r.gaze_error_rad, 0.0) << "no gaze joints: no gaze task";
    if (r.num_evaluated > 0) min_d = std::min(min_d, r.d);
    q += config.dt * r.qdot;
  }
  EXPECT_GT(min_d, 0.0) << "no pair may penetrate";
  EXPECT_LT(controller.result().error_m[0], 0.15) << "the right hand gets near its goal";
  // Held objects and gaze capsules are virtual segments on any robot; without a camera and
  // without a point fixed in B, no gaze capsule switches on.
  controller.SetGazeCapsulesEnabled(true);
  controller.Step(q);
  EXPECT_FALSE(controller.result().gaze_capsule_on[0]);
  EXPECT_TRUE(controller.AttachObject(Hand::kRight, {{0, 0, -0.1}, {0, 0, -0.2}, 0.02}));
  EXPECT_EQ(controller.Step(q).status, StepStatus::kOk);
}

TEST(RobotRoles, TheControllerNeedsTwoEndEffectors) {
  RobotDescription d = TwoArmsOnAPost();
  d.end_effectors.pop_back();
  const RobotModel model(d);
  EXPECT_THROW({ const Controller controller(model, ControllerConfig::FromModel(model)); }, ModelError);
}

TEST(RobotRoles, BadRolesAreNamedWithTheFieldAndValue) {
  RobotDescription d = TwoArmsOnAPost();
  d.end_effectors[1].tip = "no_such_point";
  try {
    const RobotModel model(d);
    ADD_FAILURE() << "accepted an unknown tip point in " << model.name();
  } catch (const ModelError& e) {
    EXPECT_STREQ(e.what(), "end_effectors[1].tip: 'no_such_point' is not a point");
  }
}

TEST(RobotRoles, TheNativeModelSaysItsRolesWithItsGroups) {
  const RobotModel& model = testing::Humanoid();
  ASSERT_EQ(model.end_effectors().size(), 2u);
  EXPECT_EQ(model.end_effectors()[0].name, "right");
  EXPECT_EQ(model.RoleJoints(JointRole::kBase).size(), 3u);  // heel x, y, yaw
  EXPECT_EQ(model.RoleJoints(JointRole::kBody).size(), 6u);  // the virtual link
  EXPECT_EQ(model.RoleJoints(JointRole::kGaze).size(), 2u);  // pan, tilt
  EXPECT_EQ(model.RoleJoints(JointRole::kLimb).size(), 10u);
  const EndEffector& left = model.end_effectors()[1];
  ASSERT_EQ(left.limb_segments.size(), 2u);
  EXPECT_EQ(model.segments()[static_cast<size_t>(left.limb_segments[0])].name, "l_hand");
  EXPECT_EQ(model.segments()[static_cast<size_t>(left.limb_segments[1])].name, "l_forearm");
  EXPECT_GE(model.camera().point, 0);
  EXPECT_EQ(model.torso_segments().size(), 4u);  // chest, body and the shoulder shells
}

}  // namespace
}  // namespace pointguard::control
