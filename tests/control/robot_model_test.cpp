// RobotModel built from descriptions in code: the tree, its index sets, and validation
// messages that name the field path and the value (the loader adds file and line).
#include "pointguard/control/robot_model.h"

#include <gtest/gtest.h>

namespace pointguard::control {
namespace {

// A two-link arm on a prismatic base: base (x) -> shoulder (revolute z) -> elbow (revolute z).
RobotDescription TwoLinkArm() {
  RobotDescription d;
  d.name = "two_link";
  d.base = "base";
  d.upper_body = "base";
  auto joint = [](std::string name, std::string parent, JointType type, Eigen::Vector3d axis,
                  Eigen::Vector3d origin, double lower, double upper, std::string group, bool avoidance) {
    JointDescription j;
    j.name = std::move(name);
    j.parent = std::move(parent);
    j.type = type;
    j.axis = axis;
    j.origin_xyz = origin;
    j.lower = lower;
    j.upper = upper;
    j.velocity = 1.0;
    j.group = std::move(group);
    j.avoidance = avoidance;
    return j;
  };
  const JointDescription base = joint("base", "", JointType::kPrismatic, {1, 0, 0}, {0, 0, 0}, -1, 1, "heel", false);
  const JointDescription shoulder = joint("shoulder", "base", JointType::kRevolute, {0, 0, 2}, {0, 0, 1}, -2, 2, "arm", true);
  JointDescription elbow = joint("elbow", "shoulder", JointType::kRevolute, {0, 0, 1}, {0.5, 0, 0}, -2, 1, "arm", true);
  elbow.centre = 0.5;
  d.joints = {base, shoulder, elbow};
  d.segments = {{"trunk", "base", {Primitive::MakeSphere({{0, 0, 0.5}, 0.2})}},
                {"forearm", "elbow", {Primitive::MakeCapsule({{0, 0, 0}, {0.4, 0, 0}, 0.05})}}};
  d.pairs = {{"forearm", "trunk"}};
  return d;
}

std::string ErrorOf(const RobotDescription& d) {
  try {
    RobotModel model(d);
  } catch (const ModelError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the description must be rejected";
  return "";
}

TEST(RobotModel, BuildsTheTreeAndItsIndexSets) {
  const RobotModel model(TwoLinkArm());
  EXPECT_EQ(model.num_joints(), 3);
  EXPECT_TRUE(model.joint(1).axis.isApprox(Eigen::Vector3d::UnitZ())) << "axes are normalised";
  EXPECT_TRUE(model.Moves(0, 2) && model.Moves(1, 2) && model.Moves(2, 2));
  EXPECT_FALSE(model.Moves(2, 1)) << "a child does not move its parent";
  EXPECT_FALSE(model.Moves(0, kWorld));
  EXPECT_EQ(std::vector<int>(model.support(2).begin(), model.support(2).end()), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(std::vector<int>(model.avoidance_joints().begin(), model.avoidance_joints().end()),
            (std::vector<int>{1, 2}));
  EXPECT_EQ(model.GroupJoints("arm").size(), 2u);
  EXPECT_THROW(model.GroupJoints("leg"), ModelError);
  EXPECT_DOUBLE_EQ(model.centre_configuration()[1], 0.0) << "centre defaults to mid-range";
  EXPECT_DOUBLE_EQ(model.centre_configuration()[2], 0.5);
  EXPECT_EQ(model.FindSegment("forearm"), 1);
  EXPECT_EQ(model.FindSegment("hand"), -1);
  EXPECT_THROW(model.SegmentIndex("hand"), ModelError);
}

TEST(RobotModel, JointsMayBeListedChildFirst) {
  RobotDescription d = TwoLinkArm();
  std::swap(d.joints[0], d.joints[2]);  // elbow, shoulder, base
  const RobotModel model(d);
  const std::span<const int> order = model.topological_order();
  ASSERT_EQ(order.size(), 3u);
  EXPECT_EQ(model.joint(order[0]).name, "base");
  EXPECT_EQ(model.joint(order[2]).name, "elbow");
}

TEST(RobotModel, InvalidDescriptionsNameFieldAndValue) {
  RobotDescription d = TwoLinkArm();
  d.joints[2].parent = "shoulder_x";
  EXPECT_EQ(ErrorOf(d), "joints[2].parent: 'shoulder_x' is not a joint");
  d = TwoLinkArm();
  d.joints[0].parent = "elbow";
  EXPECT_EQ(ErrorOf(d), "joints[0].parent: 'elbow' closes a kinematic cycle (base -> elbow -> shoulder -> base)");
  d = TwoLinkArm();
  d.joints[1].parent = "shoulder";
  EXPECT_EQ(ErrorOf(d), "joints[1].parent: 'shoulder' is the joint itself");
  d = TwoLinkArm();
  d.segments[1].primitives[0].radius = -0.05;
  EXPECT_EQ(ErrorOf(d), "segments[1].primitives[0].radius: -0.05 is not positive");
  d = TwoLinkArm();
  d.pairs[0].second = "torso";
  EXPECT_EQ(ErrorOf(d), "collision_pairs.pairs[0][1]: 'torso' is not a segment");
  d = TwoLinkArm();
  d.joints[1].origin_xyz.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorOf(d), "joints[1].origin.xyz[1]: inf is not finite");
  d = TwoLinkArm();
  d.joints[2].lower = 1.5;
  EXPECT_EQ(ErrorOf(d), "joints[2].limits.lower: 1.5 is above upper 1");
  d = TwoLinkArm();
  d.segments[1].name = "trunk";
  EXPECT_EQ(ErrorOf(d), "segments[1].name: 'trunk' is a duplicate of segments[0].name");
  d = TwoLinkArm();
  d.joints[2].rest = 1.5;
  EXPECT_EQ(ErrorOf(d), "joints[2].rest: 1.5 is outside the limits [-2, 1]");
  d = TwoLinkArm();
  d.joints[1].axis.setZero();
  EXPECT_EQ(ErrorOf(d), "joints[1].axis: has zero length");
  d = TwoLinkArm();
  d.parameters.d_b = 0.05;
  EXPECT_EQ(ErrorOf(d), "parameters.d_b: 0.05 is not below d_a 0.04");
  d = TwoLinkArm();
  d.joints[0].velocity = 0.0;
  EXPECT_EQ(ErrorOf(d), "joints[0].limits.velocity: 0 is not positive");
  d = TwoLinkArm();
  d.segments[0].primitives.clear();
  EXPECT_EQ(ErrorOf(d), "segments[0].primitives: a segment needs at least one sphere or capsule");
}

TEST(RobotModel, AllNonAdjacentSkipsPairsThatCannotMoveOrTouchAtRest) {
  RobotDescription d = TwoLinkArm();
  d.segments.push_back({"upper_arm", "shoulder", {Primitive::MakeCapsule({{0, 0, 0}, {0.5, 0, 0}, 0.05})}});
  d.segments.push_back({"plate", "base", {Primitive::MakeSphere({{0, 0, -1.0}, 0.1})}});
  d.pair_selection = PairSelection::kAllNonAdjacent;
  const RobotModel model(d);
  // trunk-plate: same link; upper_arm-forearm: touch at the elbow. The rest are checked.
  std::vector<std::pair<std::string, std::string>> names;
  for (const SegmentPair& p : model.collision_pairs()) {
    names.emplace_back(model.segments()[static_cast<size_t>(p.a)].name, model.segments()[static_cast<size_t>(p.b)].name);
  }
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"trunk", "forearm"}, {"trunk", "upper_arm"}, {"forearm", "plate"}, {"upper_arm", "plate"}};
  EXPECT_EQ(names, expected);
}

}  // namespace
}  // namespace pointguard::control
