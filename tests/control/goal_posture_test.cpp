// The goal-posture search: what it returns reaches the goals within the limits with a clear
// path, it is deterministic, it moves only the searched arms, and it says when it finds nothing;
// the direct way's rollout tells the goals the reactive step reaches from those it does not.
#include <gtest/gtest.h>

#include <random>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/goal_posture.h"
#include "pointguard/control/kinematics.h"
#include "support/robot_files.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using ::pointguard::testing::Humanoid;

constexpr double kDb = 0.01;  // m, the native model's d_b

struct Goals {
  std::array<Vector3d, kNumHands> p_W;
  JointVector q;  // the posture they were taken from
};

std::array<Vector3d, kNumHands> Tips(const RobotModel& model, const JointVector& q) {
  KinematicsWorkspace ws(model);
  ForwardKinematics(model, q, ws);
  return {ws.PointInWorld(model.points()[static_cast<size_t>(model.end_effectors()[0].tip_point)]),
          ws.PointInWorld(model.points()[static_cast<size_t>(model.end_effectors()[1].tip_point)])};
}

double ClosestPair(const RobotModel& model, const JointVector& q) {
  KinematicsWorkspace ws(model);
  ForwardKinematics(model, q, ws);
  CollisionWorld world(model, 0, 0, 0);
  world.UpdatePoses(ws);
  CollisionReport report(256);
  world.Evaluate(0.0, report);
  return report.closest.distance;
}

// Goals the robot can reach: both tips at a random arm posture clear of the orange zone.
Goals ReachableGoals(const RobotModel& model, const GoalPostureSearch& search, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  while (true) {
    JointVector q = model.rest_configuration();
    for (const Hand hand : kHands) {
      for (const int j : search.arm_joints(hand)) q[j] = model.joint(j).lower + (model.joint(j).upper - model.joint(j).lower) * unit(rng);
    }
    if (ClosestPair(model, q) > kDb) return {Tips(model, q), q};
  }
}

TEST(GoalPosture, ArmJointsAreTheJointsBetweenTheUpperBodyAndEachTip) {
  const RobotModel& model = Humanoid();
  const GoalPostureSearch search(model);
  ASSERT_EQ(search.arm_joints(Hand::kRight).size(), 5u);
  ASSERT_EQ(search.arm_joints(Hand::kLeft).size(), 5u);
  EXPECT_EQ(model.joint(search.arm_joints(Hand::kRight).front()).name, "r_shoulder_pitch");
  EXPECT_EQ(model.joint(search.arm_joints(Hand::kLeft).back()).name, "l_wrist_yaw");
}

// Property over 40 goal pairs: a posture found puts both tips on their goals, keeps every joint
// inside its limits, moves nothing but the arms and keeps every pair clear of the orange zone.
TEST(GoalPosture, AFoundPostureReachesBothGoalsInsideTheLimitsAndClear) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch search(model, GoalPostureOptions{.clearance_m = kDb});
  const JointVector rest = model.rest_configuration();
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Goals goals = ReachableGoals(model, search, seed);
    JointVector q_goal;
    if (!search.Search(rest, goals.p_W, {true, true}, q_goal)) {
      EXPECT_EQ(q_goal, rest) << "seed " << seed << ": nothing found leaves q as it was";
      continue;
    }
    ++found;
    const std::array<Vector3d, kNumHands> tips = Tips(model, q_goal);
    for (size_t h = 0; h < kNumHands; ++h) EXPECT_LE((tips[h] - goals.p_W[h]).norm(), 0.001) << "seed " << seed;
    for (int j = 0; j < model.num_joints(); ++j) {
      EXPECT_GE(q_goal[j], model.joint(j).lower) << "seed " << seed << " " << model.joint(j).name;
      EXPECT_LE(q_goal[j], model.joint(j).upper) << "seed " << seed << " " << model.joint(j).name;
      const bool arm = std::ranges::count(search.arm_joints(Hand::kRight), j) + std::ranges::count(search.arm_joints(Hand::kLeft), j) > 0;
      if (!arm) {
        EXPECT_EQ(q_goal[j], rest[j]) << "seed " << seed << " " << model.joint(j).name;
      }
    }
    EXPECT_GT(ClosestPair(model, q_goal), kDb) << "seed " << seed;
  }
  EXPECT_GE(found, 36) << "of 40 goal pairs the robot can reach";
}

TEST(GoalPosture, TheSameInputsGiveTheSamePosture) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch a(model), b(model);
  std::uint64_t seed = 1;
  JointVector qa, qb, qa_again;
  while (!a.Search(model.rest_configuration(), ReachableGoals(model, a, seed).p_W, {true, true}, qa)) ++seed;
  const Goals goals = ReachableGoals(model, a, seed);
  ASSERT_TRUE(a.Search(model.rest_configuration(), goals.p_W, {true, true}, qa));
  ASSERT_TRUE(b.Search(model.rest_configuration(), goals.p_W, {true, true}, qb));
  ASSERT_TRUE(a.Search(model.rest_configuration(), goals.p_W, {true, true}, qa_again));
  EXPECT_EQ(qa, qb);
  EXPECT_EQ(qa, qa_again) << "a search does not depend on the searches before it";
}

TEST(GoalPosture, OnlyTheSearchedHandsArmMoves) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch search(model);
  const Goals goals = ReachableGoals(model, search, 3);
  const JointVector rest = model.rest_configuration();
  JointVector q_goal;
  ASSERT_TRUE(search.Search(rest, goals.p_W, {true, false}, q_goal));
  for (const int j : search.arm_joints(Hand::kLeft)) EXPECT_EQ(q_goal[j], rest[j]) << model.joint(j).name;
  EXPECT_LE((Tips(model, q_goal)[0] - goals.p_W[0]).norm(), 0.001);
}

TEST(GoalPosture, AGoalBeyondTheArmFindsNothing) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch search(model);
  const JointVector rest = model.rest_configuration();
  std::array<Vector3d, kNumHands> p_W = Tips(model, rest);
  p_W[0] = Vector3d(1.5, -0.2, 1.0);  // 1 m beyond the shoulder
  JointVector q_goal;
  EXPECT_FALSE(search.Search(rest, p_W, {true, false}, q_goal));
  EXPECT_EQ(q_goal, rest);
  EXPECT_GT(search.evaluations(), 0);
}

// The direct way's rollout: what the reactive step reaches on its own needs no detour.
TEST(GoalPosture, TheDirectWayReachesAGoalInFrontOfTheHand) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch search(model, GoalPostureOptions{.clearance_m = kDb, .path_clearance_m = 0.04});
  const JointVector rest = model.rest_configuration();
  std::array<Vector3d, kNumHands> p_W = Tips(model, rest);
  p_W[0] += Vector3d(0.10, 0.0, 0.20);  // forward and up, within the arm's 0.57 m
  EXPECT_TRUE(search.DirectWayReaches(rest, p_W, {true, false}));
  EXPECT_GT(search.evaluations(), 5) << "a 22 cm move is more than a few 2 cm steps";
  EXPECT_TRUE(search.DirectWayReaches(rest, Tips(model, rest), {true, true})) << "already there";
}

TEST(GoalPosture, TheDirectWayDoesNotReachAGoalBeyondTheArm) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch search(model, GoalPostureOptions{.clearance_m = kDb, .path_clearance_m = 0.04});
  const JointVector rest = model.rest_configuration();
  std::array<Vector3d, kNumHands> p_W = Tips(model, rest);
  p_W[0] = Vector3d(1.5, -0.2, 1.0);
  EXPECT_FALSE(search.DirectWayReaches(rest, p_W, {true, false}));
}

// Free seed 194 of `pointguard reach --seed 11`: straight at the right goal, behind the right
// shoulder, the forearm comes to rest on the chest (as in
// ReachBenchmark.WithGoalPosturesTheForearmOnTheChestGoesRound). The rollout sees it, and a
// searched posture goes round.
TEST(GoalPosture, TheDirectWayToAGoalBehindTheShoulderStopsOnTheChest) {
  const RobotModel& model = Humanoid();
  GoalPostureSearch search(model, GoalPostureOptions{.clearance_m = kDb, .path_clearance_m = 0.04});
  const JointVector rest = model.rest_configuration();
  const std::array<Vector3d, kNumHands> p_W = {Vector3d(-0.21065916, -0.271932213, 0.966811603),
                                               Vector3d(-0.0687916236, 0.439913436, 1.16335429)};
  EXPECT_FALSE(search.DirectWayReaches(rest, p_W, {true, true}));
  JointVector q_goal;
  EXPECT_TRUE(search.Search(rest, p_W, {true, true}, q_goal));
}

}  // namespace
}  // namespace pointguard::control
