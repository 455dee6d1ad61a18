// Pointing at targets beyond the arm's reach (control/pointing.h): the error's definition, the
// pointing goal, the arm's length on two robots, and the controller pointing with it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "pointguard/control/controller.h"
#include "pointguard/control/pointing.h"
#include "support/robot_files.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
using ::pointguard::testing::Humanoid;
using ::pointguard::testing::Talos;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Pointing, ErrorIsTheAngleAtTheShoulder) {
  const Vector3d S(0.1, -0.2, 1.0);
  EXPECT_NEAR(PointingErrorRad(S, S + Vector3d(0.5, 0, 0), S + Vector3d(2, 0, 0)), 0.0, 1e-15) << "on the ray, at any distance";
  EXPECT_NEAR(PointingErrorRad(S, S + Vector3d(0.5, 0, 0), S + Vector3d(0, 0, 1)), 0.5 * std::numbers::pi, 1e-15);
  EXPECT_NEAR(PointingErrorRad(S, S + Vector3d(-0.5, 0, 0), S + Vector3d(1, 0, 0)), std::numbers::pi, 1e-15);
  // Small angles stay exact (acos of a dot product loses them below about 1e-8 rad).
  EXPECT_NEAR(PointingErrorRad(S, S + Vector3d(1, 1e-9, 0), S + Vector3d(1, 0, 0)), 1e-9, 1e-15);
  EXPECT_EQ(PointingErrorRad(S, S, S + Vector3d(1, 0, 0)), 0.0) << "a hand at the shoulder points nowhere: 0, not NaN";
}

TEST(Pointing, GoalIsTheTargetWithinReachAndOnTheRayBeyondIt) {
  const Vector3d S(0, -0.17, 1.2);
  Vector3d goal;
  const Vector3d near = S + Vector3d(0.3, 0.1, 0.0);
  EXPECT_FALSE(PointingGoal(S, near, 0.5, goal));
  EXPECT_EQ(goal, near);
  const Vector3d far = S + Vector3d(1.2, 0.4, 0.3);
  EXPECT_TRUE(PointingGoal(S, far, 0.5, goal));
  EXPECT_NEAR((goal - S).norm(), 0.5, 1e-12);
  EXPECT_NEAR(PointingErrorRad(S, goal, far), 0.0, 1e-12);
}

// The arm's length is the straight arm's shoulder-to-tip distance: no posture reaches farther.
TEST(Pointing, ArmLengthBoundsEveryPostureAndTheStraightArmMeetsIt) {
  const RobotModel& model = Humanoid();
  const Arm right = ArmOf(model, model.end_effectors()[0]);
  ASSERT_EQ(right.shoulder_link, model.JointIndex("r_shoulder_pitch"));
  EXPECT_NEAR(right.length_m, 0.23 + 0.20 + 0.14, 1e-12);
  KinematicsWorkspace kinematics(model);
  VectorXd q = model.rest_configuration();
  q[model.JointIndex("r_elbow")] = 0.0;
  ForwardKinematics(model, q, kinematics);
  const BodyPoint& tip = model.points()[static_cast<size_t>(model.end_effectors()[0].tip_point)];
  EXPECT_NEAR((kinematics.PointInWorld(tip) - kinematics.X_WL(right.shoulder_link).translation()).norm(), right.length_m, 1e-12);

  for (const RobotModel* robot : {&Humanoid(), &Talos()}) {
    KinematicsWorkspace fk(*robot);
    std::mt19937_64 rng(7);
    for (const EndEffector& hand : robot->end_effectors()) {
      const Arm arm = ArmOf(*robot, hand);
      ASSERT_NE(arm.shoulder_link, kWorld) << robot->name() << " " << hand.name;
      double farthest = 0.0;
      for (int trial = 0; trial < 500; ++trial) {
        VectorXd sample = robot->rest_configuration();
        for (int j = 0; j < robot->num_joints(); ++j) {
          sample[j] = std::uniform_real_distribution<double>(robot->joint(j).lower, robot->joint(j).upper)(rng);
        }
        ForwardKinematics(*robot, sample, fk);
        const double reach = (fk.PointInWorld(robot->points()[static_cast<size_t>(hand.tip_point)]) -
                              fk.X_WL(arm.shoulder_link).translation()).norm();
        farthest = std::max(farthest, reach);
      }
      EXPECT_LE(farthest, arm.length_m + 1e-9) << robot->name() << " " << hand.name;
      EXPECT_GT(farthest, 0.8 * arm.length_m) << robot->name() << " " << hand.name << ": the bound must be near what postures reach";
    }
  }
}

struct Pointed {
  double error_rad;   // at the shoulder, against the target
  double extension;   // |tip - shoulder| / arm length
  double gaze_clearance_m;  // the hand's segment to its gaze capsule (+inf without capsules)
  bool pointing;
};

Pointed PointAt(const Vector3d& target, bool pointing, bool gaze_capsules) {
  const RobotModel& model = Humanoid();
  ControllerConfig config = ControllerConfig::FromModel(model);
  config.pointing = pointing;
  config.gaze_margin = 0.0;
  config.grasp_radius = 0.0;
  Controller controller(model, config);
  controller.SetGazeCapsulesEnabled(gaze_capsules);
  VectorXd q = model.rest_configuration();
  for (int i = 0; i < 1000; ++i) {  // 5 s, the goal set every tick as the closed loop does
    controller.SetTarget(Hand::kRight, target);
    q += config.dt * controller.Step(q).qdot;
  }
  const StepResult& r = controller.Step(q);
  const Arm arm = ArmOf(model, model.end_effectors()[0]);
  double clearance = std::numeric_limits<double>::infinity();
  const int gaze = controller.gaze_segment(Hand::kRight);
  if (r.gaze_capsule_on[0]) {
    const int hand = model.SegmentIndex("r_hand");
    for (const Primitive& a : controller.world().WorldPrimitives(hand)) {
      for (const Primitive& b : controller.world().WorldPrimitives(gaze)) clearance = std::min(clearance, PrimitiveDistance(a, b).distance);
    }
  }
  return {PointingErrorRad(r.p_W_shoulder[0], r.p_W_hand[0], target), (r.p_W_hand[0] - r.p_W_shoulder[0]).norm() / arm.length_m,
          clearance, r.pointing[0]};
}

TEST(Pointing, ControllerExtendsTheArmAlongTheRayToATargetOutOfReach) {
  const Vector3d far(1.6, -0.5, 1.3);  // about 1.6 m from the right shoulder
  const Pointed reach = PointAt(far, /*pointing=*/false, /*gaze_capsules=*/false);
  const Pointed point = PointAt(far, /*pointing=*/true, /*gaze_capsules=*/false);
  EXPECT_FALSE(reach.pointing);
  EXPECT_TRUE(point.pointing);
  EXPECT_LT(point.error_rad, 0.5 * kDeg) << "the hand must end on the shoulder-target ray";
  EXPECT_NEAR(point.extension, ControllerConfig{}.pointing_reach, 0.02) << "at pointing_reach of the arm's length";
  EXPECT_LE(point.error_rad, reach.error_rad + 1e-3) << "pointing must not point worse than a failed reach";
}

TEST(Pointing, GoalWithinReachIsReachedNotPointedAt) {
  const Vector3d near(0.35, -0.25, 0.95);
  const Pointed point = PointAt(near, /*pointing=*/true, /*gaze_capsules=*/false);
  EXPECT_FALSE(point.pointing);
  EXPECT_LT(point.error_rad, 1.0 * kDeg);
}

// The cameras' lines of sight converge with the pointing ray at the target: the goal moves
// back along the ray until the hand keeps d_a from the gaze capsules, so the hand points
// without entering the line of sight.
TEST(Pointing, GoalStaysClearOfTheGazeCapsules) {
  const Vector3d far(1.2, -0.3, 1.1);
  const Pointed point = PointAt(far, /*pointing=*/true, /*gaze_capsules=*/true);
  EXPECT_TRUE(point.pointing);
  EXPECT_LT(point.error_rad, 1.0 * kDeg);
  EXPECT_GE(point.gaze_clearance_m, ControllerConfig{}.d_a - 0.005);
  EXPECT_GE(point.extension, 0.45) << "the arm must stay extended, not fold onto the body";
}

}  // namespace
}  // namespace pointguard::control
