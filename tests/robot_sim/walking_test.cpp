// Tests of the walking pattern generator (robot_sim/walking.h).
#include <gtest/gtest.h>

#include <cmath>

#include "pointguard/control/collision_world.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/walking.h"
#include "support/robot_files.h"

namespace pointguard::robot_sim {
namespace {

using ::pointguard::testing::Humanoid;

TEST(WalkingPattern, WalksTheCommandedDistanceAndStops) {
  WalkCommand command;  // 1.5 m, as in the paper's Fig. 8
  const WalkingPattern walk(Humanoid(), command);
  EXPECT_EQ(walk.Evaluate(0.0).heel_x, 0.0);
  EXPECT_FALSE(walk.Evaluate(0.0).walking);
  const WalkState end = walk.Evaluate(walk.end_time() + 1.0);
  EXPECT_TRUE(end.done);
  EXPECT_NEAR(end.heel_x, 1.5, 1e-12);
  EXPECT_NEAR(end.p_W_foot[0].x(), 1.5, 1e-12);
  EXPECT_NEAR(end.p_W_foot[1].x(), 1.5, 1e-12);
  // The heel frame moves forward monotonically and continuously.
  double previous = 0.0;
  for (double t = 0.0; t < walk.end_time() + 0.5; t += 0.005) {
    const double x = walk.Evaluate(t).heel_x;
    EXPECT_GE(x, previous - 1e-12);
    EXPECT_LT(x - previous, 0.005) << "the heel must not jump at t = " << t;
    previous = x;
  }
}

TEST(WalkingPattern, AlternatesFeetAndKeepsOneOnTheFloor) {
  const WalkingPattern walk(Humanoid(), WalkCommand{});
  for (double t = 0.0; t < walk.end_time(); t += 0.01) {
    const WalkState s = walk.Evaluate(t);
    EXPECT_TRUE(s.p_W_foot[0].z() < 1e-9 || s.p_W_foot[1].z() < 1e-9) << "both feet in the air at t = " << t;
  }
}

TEST(WalkingPattern, PosesTheLegSegmentsAndTheHeelJoints) {
  const control::RobotModel& model = Humanoid();
  const WalkingPattern walk(model, WalkCommand{});
  control::CollisionWorld world(model);
  Eigen::VectorXd q = model.rest_configuration();
  const double t = walk.command().start_time + 0.5 * walk.command().step_period;  // mid-swing of the right foot
  walk.Apply(walk.Evaluate(t), q, world);
  EXPECT_GT(q[model.JointIndex("heel_x")], 0.0);
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, q, ws);
  world.UpdatePoses(ws);
  const int foot = model.SegmentIndex("r_foot");
  EXPECT_GT(world.WorldPrimitives(foot)[0].a.z(), 0.045 + 0.01) << "the swing foot should be lifted";
  // The thigh still starts at the hip.
  const int thigh = model.SegmentIndex("r_thigh");
  const Eigen::Vector3d hip = ws.X_WB() * model.segments()[static_cast<size_t>(thigh)].primitives[0].a;
  EXPECT_NEAR((world.WorldPrimitives(thigh)[0].a - hip).norm(), 0.0, 1e-9);
}

// The controller's velocity dampers see the legs only through SetSegmentVelocity: the velocity
// Apply reports for a point on a swinging leg must be its motion between two evaluations.
TEST(WalkingPattern, LegSegmentVelocitiesMatchTheirMotion) {
  const control::RobotModel& model = Humanoid();
  const WalkingPattern walk(model, WalkCommand{});
  control::KinematicsWorkspace ws(model);
  control::CollisionWorld now(model), later(model);
  constexpr double kH = 1e-5;  // s
  int checked = 0;
  // Mid-step instants: at touch-down the legs are straight and the knee starts bending as the
  // square root of time, where no finite velocity describes it.
  for (double phase = 0.3; walk.command().start_time + phase * walk.command().step_period < walk.end_time(); phase += 0.35) {
    const double t = walk.command().start_time + phase * walk.command().step_period;
    Eigen::VectorXd q = model.rest_configuration(), q_later = q;
    walk.Apply(walk.Evaluate(t), q, now);
    walk.Apply(walk.Evaluate(t + kH), q_later, later);
    control::ForwardKinematics(model, q, ws);
    now.UpdatePoses(ws);
    control::ForwardKinematics(model, q, ws);  // the same B: the legs' motion within B only
    later.UpdatePoses(ws);
    for (const char* name : {"r_thigh", "l_lower_leg", "r_foot"}) {
      const int s = model.SegmentIndex(name);
      const control::Primitive& a = now.WorldPrimitives(s)[0];
      const control::Primitive& b = later.WorldPrimitives(s)[0];
      const Eigen::Vector3d v_fd = (b.b - a.b) / kH;  // the far end of the capsule, a point of the segment
      const Eigen::Vector3d v = now.SegmentPointVelocity(s, a.b);
      EXPECT_NEAR((v - v_fd).norm(), 0.0, 5e-3 + 0.05 * v_fd.norm()) << name << " at t = " << t << ": " << v.transpose()
                                                                     << " vs finite difference " << v_fd.transpose();
      checked += v_fd.norm() > 0.05 ? 1 : 0;
    }
  }
  EXPECT_GT(checked, 5) << "the walk should swing the legs at more than 5 cm/s";
}

}  // namespace
}  // namespace pointguard::robot_sim
