// The reaching benchmark: goals in their sets by construction, deterministic per seed, and one
// end-to-end trial for every outcome that trials.csv can name.
#include <gtest/gtest.h>

#include <string>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/reach_benchmark.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "support/robot_files.h"

namespace pointguard::robot_sim {
namespace {

using Eigen::Vector3d;

using ::pointguard::testing::Humanoid;

control::ControllerConfig ReachConfig() { return control::ControllerConfig::FromModel(Humanoid()); }

// The tips at the rest posture, right then left.
std::array<Vector3d, 2> RestTips(const ReachSetup& setup) {
  const control::RobotModel& model = setup.model();
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, model.rest_configuration(), ws);
  return {ws.PointInWorld(model.points()[static_cast<size_t>(model.PointIndex(setup.config().right_tip))]),
          ws.PointInWorld(model.points()[static_cast<size_t>(model.PointIndex(setup.config().left_tip))])};
}

ReachGoal GoalAt(const std::array<Vector3d, 2>& p_W) {
  ReachGoal goal;
  goal.p_W = p_W;
  return goal;
}

TEST(ReachBenchmark, ArmJointsAreTheJointsBetweenUpperBodyAndTips) {
  const ReachSetup setup(Humanoid(), ReachConfig());
  std::vector<std::string> names;
  for (const int j : setup.arm_joints()) names.push_back(Humanoid().joint(j).name);
  EXPECT_EQ(names.size(), 10u) << "5 per arm: 3 shoulder, elbow, wrist";
  for (const std::string& name : names) {
    EXPECT_TRUE(name.starts_with("r_") || name.starts_with("l_")) << name << " is not an arm joint";
  }
  std::vector<std::string> limbs;
  for (const int s : setup.limb_segments()) limbs.push_back(Humanoid().segments()[static_cast<size_t>(s)].name);
  EXPECT_EQ(limbs, (std::vector<std::string>{"r_forearm", "l_forearm", "r_hand", "l_hand"}));
}

TEST(ReachBenchmark, SampledGoalsLieInTheirSetAtTheirPosture) {
  const control::ControllerConfig config = ReachConfig();
  const ReachSetup setup(Humanoid(), config);
  control::KinematicsWorkspace ws(Humanoid());
  control::CollisionWorld world(Humanoid(), 0, 0, 0);
  control::CollisionReport all(64), limb(64);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    for (const GoalSet set : {GoalSet::kFree, GoalSet::kNearBody}) {
      const ReachGoal goal = setup.SampleGoal(set, seed);
      control::ForwardKinematics(Humanoid(), goal.q, ws);
      world.UpdatePoses(ws);
      world.Evaluate(0.0, all);
      world.Evaluate(setup.limb_pairs(), 0.0, limb);
      EXPECT_DOUBLE_EQ(all.closest.distance, goal.clearance_m);
      EXPECT_GT(goal.clearance_m, config.d_b) << "seed " << seed << ": a checked pair in the orange zone";
      if (set == GoalSet::kFree) {
        EXPECT_GE(goal.clearance_m, config.d_a) << "seed " << seed;
      } else {
        EXPECT_LT(limb.closest.distance, config.d_a) << "seed " << seed << ": no forearm or hand pair near the body";
      }
      const Vector3d p_right = ws.PointInWorld(Humanoid().points()[static_cast<size_t>(Humanoid().PointIndex(config.right_tip))]);
      EXPECT_TRUE(p_right.isApprox(goal.p_W[0], 1e-12)) << "the goal is the tip at the goal posture";
      for (int j = 0; j < Humanoid().num_joints(); ++j) {
        EXPECT_GE(goal.q[j], Humanoid().joint(j).lower);
        EXPECT_LE(goal.q[j], Humanoid().joint(j).upper);
      }
    }
  }
}

TEST(ReachBenchmark, TheSameSeedGivesTheSameGoalAndTrial) {
  const ReachSetup setup(Humanoid(), ReachConfig());
  const ReachGoal a = setup.SampleGoal(GoalSet::kNearBody, 42);
  const ReachGoal b = setup.SampleGoal(GoalSet::kNearBody, 42);
  const ReachGoal c = setup.SampleGoal(GoalSet::kNearBody, 43);
  EXPECT_EQ(a.q, b.q);
  EXPECT_NE(a.q, c.q);
  const ReachTrial ta = setup.Run(a), tb = setup.Run(b);
  EXPECT_EQ(ta.outcome, tb.outcome);
  EXPECT_EQ(ta.final_error_m, tb.final_error_m);
  EXPECT_EQ(ta.time_to_reach_s, tb.time_to_reach_s);
  EXPECT_EQ(ta.min_distance_m, tb.min_distance_m);
}

TEST(ReachBenchmark, ClassificationOrdersPenetrationThenReachThenMotion) {
  const ReachCriteria criteria;
  EXPECT_EQ(ClassifyReach({.penetrations = 1, .reached = true}, criteria), ReachOutcome::kPenetration)
      << "a penetration fails a trial that reached";
  EXPECT_EQ(ClassifyReach({.reached = true, .tip_speed_mps = 1.0}, criteria), ReachOutcome::kReached);
  EXPECT_EQ(ClassifyReach({.tip_speed_mps = 0.01}, criteria), ReachOutcome::kTimeout) << "still moving at the end";
  EXPECT_EQ(ClassifyReach({.tip_speed_mps = 0.01, .joint_at_limit = true}, criteria), ReachOutcome::kTimeout);
  EXPECT_EQ(ClassifyReach({.tip_speed_mps = 0.0001, .joint_at_limit = true}, criteria), ReachOutcome::kJointLimit);
  EXPECT_EQ(ClassifyReach({.tip_speed_mps = 0.0001}, criteria), ReachOutcome::kLocalMinimum);
  EXPECT_EQ(ClassifyReach({.tip_speed_mps = 0.0001, .pair_in_yellow_zone = true, .joint_at_limit = true}, criteria),
            ReachOutcome::kLocalMinimum)
      << "a pair holding the arm is the cause, whatever joint is near its limit";
}

TEST(ReachBenchmark, AGoalBesideTheRestPostureIsReachedAndHeld) {
  const ReachSetup setup(Humanoid(), ReachConfig());
  std::array<Vector3d, 2> p = RestTips(setup);
  p[0] += Vector3d(0.10, -0.02, 0.10);
  p[1] += Vector3d(0.10, 0.02, 0.10);
  const ReachTrial t = setup.Run(GoalAt(p));
  EXPECT_EQ(t.outcome, ReachOutcome::kReached) << ReachOutcomeName(t.outcome);
  EXPECT_GT(t.time_to_reach_s, 0.1) << "a 14 cm move takes time";
  EXPECT_LE(t.time_to_reach_s, 5.0);
  EXPECT_LE(t.max_final_error_m(), 0.01);
  EXPECT_EQ(t.penetrations, 0);
}

TEST(ReachBenchmark, AGoalBeyondTheArmEndsAtAJointLimit) {
  const ReachSetup setup(Humanoid(), ReachConfig());
  std::array<Vector3d, 2> p = RestTips(setup);
  p[0] = Vector3d(1.5, -0.2, 1.0);  // far in front: the trunk leans and turns into its limits
  const ReachTrial t = setup.Run(GoalAt(p));
  EXPECT_EQ(t.outcome, ReachOutcome::kJointLimit) << ReachOutcomeName(t.outcome);
  EXPECT_TRUE(t.limit_joint.starts_with("torso_")) << t.limit_joint;
  EXPECT_GT(t.final_error_m[0], 0.3);
}

// A sampled free goal (free seed 366 of `reach --seed 11`) that the controller does not reach:
// the left forearm comes to rest on the chest at d_b, the hand 19 mm short. (Free seed 194, the
// right forearm's, was this test's until goal postures took it round.) When the controller
// learns to escape it, take another local minimum from trials.csv.
TEST(ReachBenchmark, AForearmRestingOnTheChestIsALocalMinimum) {
  const ReachSetup setup(Humanoid(), ReachConfig());
  const ReachTrial t = setup.Run(setup.SampleGoal(GoalSet::kFree, 366));
  EXPECT_EQ(t.outcome, ReachOutcome::kLocalMinimum) << ReachOutcomeName(t.outcome) << " " << t.limit_joint;
  EXPECT_GT(t.max_final_error_m(), 0.01);
  EXPECT_LT(t.closest_distance_m, ReachConfig().d_a) << t.closest_a << " / " << t.closest_b;
  EXPECT_EQ(t.penetrations, 0);
}

// A free goal low in front (trial 97 of the free set of `reach --seed 11`): the camera cannot
// tilt down far enough to see it, and with the gaze weighted like the hands the qp bent the
// torso into four of its limits until the left arm, stretched, stopped 11 mm short. With the
// default qp_gaze_weight the gaze gives way and both hands arrive.
TEST(ReachBenchmark, InTheQpModeTheGazeDoesNotBendTheTorsoAwayFromTheHands) {
  control::ControllerConfig config = ReachConfig();
  config.mode = control::AvoidanceMode::kQp;
  control::ControllerConfig equal = config;
  equal.qp_gaze_weight = 0.2;  // the gaze rows' W_t of Eq. 5, as the qp mode used before
  const ReachSetup setup(Humanoid(), config), setup_equal(Humanoid(), equal);
  const ReachGoal goal = setup.SampleGoal(GoalSet::kFree, 108);
  const ReachTrial t = setup.Run(goal), t_equal = setup_equal.Run(goal);
  EXPECT_EQ(t.outcome, ReachOutcome::kReached) << ReachOutcomeName(t.outcome);
  EXPECT_EQ(t_equal.outcome, ReachOutcome::kJointLimit) << ReachOutcomeName(t_equal.outcome);
  EXPECT_TRUE(t_equal.limit_joint.starts_with("torso_")) << t_equal.limit_joint;
}

// Free seed 194: straight at its goal the right forearm comes to rest on the chest at d_b, 27 mm
// short; the direct way's rollout sees it, and the hand goes round along a goal posture's path.
TEST(ReachBenchmark, WithGoalPosturesTheForearmOnTheChestGoesRound) {
  control::ControllerConfig straight = ReachConfig();
  straight.goal_posture_search = false;
  const ReachSetup straight_setup(Humanoid(), straight);
  const ReachTrial stuck = straight_setup.Run(straight_setup.SampleGoal(GoalSet::kFree, 194));
  EXPECT_EQ(stuck.outcome, ReachOutcome::kLocalMinimum) << ReachOutcomeName(stuck.outcome);

  ASSERT_TRUE(ReachConfig().goal_posture_search) << "on by default";
  const ReachSetup setup(Humanoid(), ReachConfig());
  const ReachTrial t = setup.Run(setup.SampleGoal(GoalSet::kFree, 194));
  EXPECT_EQ(t.outcome, ReachOutcome::kReached) << ReachOutcomeName(t.outcome);
  EXPECT_EQ(t.penetrations, 0);
}

TEST(ReachBenchmark, ASlowReferenceStillMovingAtTheEndIsATimeout) {
  control::ControllerConfig config = ReachConfig();
  config.trajectory_speed = 0.01;  // m/s: 5.5 s cover 5.5 cm of a 20 cm move
  const ReachSetup setup(Humanoid(), config);
  std::array<Vector3d, 2> p = RestTips(setup);
  p[0] += Vector3d(0.20, 0.0, 0.0);
  const ReachTrial t = setup.Run(GoalAt(p));
  EXPECT_EQ(t.outcome, ReachOutcome::kTimeout) << ReachOutcomeName(t.outcome);
}

TEST(ReachBenchmark, QuantileInterpolates) {
  EXPECT_DOUBLE_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(Quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(Quantile({0.0, 10.0}, 0.95), 9.5);
}

}  // namespace
}  // namespace pointguard::robot_sim
