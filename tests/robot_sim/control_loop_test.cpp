// The one control loop (robot_sim/control_loop.h) that scenario, the run's closed loop and
// control-node drive: what a tick does, what it measures, and that it allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "pointguard/robot_sim/control_loop.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "support/robot_files.h"
#include "support/allocation_counter.h"

namespace pointguard::robot_sim {
namespace {

using control::Hand;
using Eigen::Vector3d;

using ::pointguard::testing::Humanoid;

control::ControllerConfig Config() { return control::ControllerConfig::FromModel(Humanoid()); }

ControlLoopOptions Everything() {
  ControlLoopOptions options;
  options.walk = WalkCommand{};
  options.walk->distance = 0.4;
  options.measures = {.self_distance = true, .virtual_distance = true, .line_of_sight = true};
  return options;
}

TEST(ControlLoop, ATickStepsAtTheSimulatorsPostureAndIntegratesTheStepsVelocity) {
  ControlLoop loop(Humanoid(), Config(), Humanoid().rest_configuration());
  loop.controller().SetTarget(Hand::kRight, Vector3d(0.35, -0.25, 0.95));
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd q_before = loop.sim().q();
    loop.Tick(0.0);
    EXPECT_EQ(loop.q_stepped(), q_before) << "without a walk the step sees the simulator's q";
    const Eigen::VectorXd expected = q_before + loop.sim().dt() * loop.result().qdot;
    EXPECT_LT((loop.sim().q() - expected).cwiseAbs().maxCoeff(), 1e-12) << "tick " << i;
  }
  EXPECT_EQ(loop.metrics().ticks, 20);
  EXPECT_EQ(loop.sim().tick(), 20);
  EXPECT_GT((loop.sim().q() - Humanoid().rest_configuration()).norm(), 1e-3) << "the arm must move to its goal";
}

TEST(ControlLoop, ATickThatDoesNotMoveHoldsThePostureButStillSteps) {
  ControlLoop loop(Humanoid(), Config(), Humanoid().rest_configuration());
  loop.controller().SetTarget(Hand::kRight, Vector3d(0.35, -0.25, 0.95));
  for (int i = 0; i < 10; ++i) loop.Tick(0.0, /*move=*/false);
  EXPECT_EQ(loop.sim().q(), Humanoid().rest_configuration());
  EXPECT_GT(loop.result().qdot.norm(), 0.0) << "the step ran (its collision status is published)";
  EXPECT_EQ(loop.metrics().ticks, 10);
}

TEST(ControlLoop, WalkingMovesTheHeelOnTheWalksClockAndTheStepSeesIt) {
  ControlLoop loop(Humanoid(), Config(), Humanoid().rest_configuration(), Everything());
  const int heel_x = Humanoid().JointIndex("heel_x");
  double t = 0.0;
  for (int i = 0; i < 600; ++i, t += loop.sim().dt()) loop.Tick(t);
  EXPECT_GT(loop.q_stepped()[heel_x], 0.1) << "3 s into a 0.4 m walk the heel is well on its way";
  EXPECT_EQ(loop.q_stepped()[heel_x], loop.sim().q()[heel_x]) << "the controller never moves the heel";
}

TEST(ControlLoop, TheMinimaAreInfiniteUntilMeasuredAndTrackEveryTick) {
  ControlLoop loop(Humanoid(), Config(), Humanoid().rest_configuration(), Everything());
  EXPECT_TRUE(std::isinf(loop.metrics().min_distance_m));
  EXPECT_TRUE(std::isinf(loop.metrics().min_self_distance_m));
  loop.controller().SetGazeCapsulesEnabled(true);
  loop.controller().SetTarget(Hand::kRight, Vector3d(0.45, 0.20, 0.90));  // across the body
  double min_d = std::numeric_limits<double>::infinity(), min_self = min_d, min_sight = min_d;
  for (int i = 0; i < 400; ++i) {
    const LoopTick& tick = loop.Tick(0.0);
    if (loop.result().num_evaluated > 0) min_d = std::min(min_d, loop.result().d);
    if (tick.self_evaluated) min_self = std::min(min_self, tick.self_distance_m);
    if (tick.line_of_sight_active) min_sight = std::min(min_sight, tick.line_of_sight_m);
  }
  const LoopMetrics& m = loop.metrics();
  EXPECT_EQ(m.min_distance_m, min_d);
  EXPECT_EQ(m.min_self_distance_m, min_self);
  EXPECT_EQ(m.min_gaze_clearance_m, min_sight);
  EXPECT_TRUE(std::isfinite(m.min_virtual_distance_m)) << "the gaze capsule was on";
  EXPECT_LE(m.min_distance_m, m.min_self_distance_m) << "the step's closest pair includes the virtual segments";
  EXPECT_EQ(m.self_penetrations, 0);
  EXPECT_EQ(m.invalid_steps, 0);
  EXPECT_EQ(m.nan_count, 0);
  EXPECT_GT(m.peak_joint_acceleration, 0.0);
}

TEST(ControlLoop, AHeldObjectIsMeasuredAgainstItsPairs) {
  ControlLoop loop(Humanoid(), Config(), Humanoid().rest_configuration());
  ASSERT_TRUE(loop.controller().AttachObject(Hand::kRight, {Vector3d(0, -0.1, -0.12), Vector3d(0, 0.1, -0.12), 0.03}));
  loop.MeasureHeldObject(Hand::kRight);
  const LoopTick& tick = loop.Tick(0.0);
  EXPECT_TRUE(std::isfinite(tick.object_distance_m));
  EXPECT_EQ(loop.metrics().min_object_distance_m, tick.object_distance_m);
}

TEST(ControlLoop, TheSameInputsGiveBitIdenticalRuns) {
  ControlLoop a(Humanoid(), Config(), Humanoid().rest_configuration(), Everything());
  ControlLoop b(Humanoid(), Config(), Humanoid().rest_configuration(), Everything());
  for (ControlLoop* loop : {&a, &b}) {
    loop->controller().SetTarget(Hand::kRight, Vector3d(0.30, 0.15, 0.85));
    loop->controller().SetTarget(Hand::kLeft, Vector3d(0.30, -0.15, 0.90));
    for (int i = 0; i < 300; ++i) loop->Tick(0.005 * i);
  }
  EXPECT_EQ(a.sim().q(), b.sim().q());
  EXPECT_EQ(a.metrics().min_distance_m, b.metrics().min_distance_m);
  EXPECT_EQ(a.metrics().pair_switches, b.metrics().pair_switches);
}

// The loop is on the 200 Hz path of the real-time run and of control-node: walking, Step,
// integration and every measurement, with virtual segments, goals and switches, allocate nothing.
TEST(ControlLoopAllocation, TickAllocatesNothingAfterSetUp) {
  ControlLoop loop(Humanoid(), Config(), Humanoid().rest_configuration(), Everything());
  control::Controller& controller = loop.controller();
  ASSERT_TRUE(controller.AttachObject(Hand::kRight, {Vector3d(0, -0.1, -0.12), Vector3d(0, 0.1, -0.12), 0.03}));
  loop.MeasureHeldObject(Hand::kRight);
  controller.SetGazeCapsulesEnabled(true);
  loop.Tick(0.0);  // warm-up outside the count (nothing lazy is expected, but be fair)
  testing::AllocationCounter counter;
  controller.SetTarget(Hand::kRight, Vector3d(0.25, 0.10, 0.80));  // across the body
  controller.SetTarget(Hand::kLeft, Vector3d(0.25, -0.10, 0.85));  // the arms must cross
  std::int64_t near_ticks = 0;
  for (int i = 1; i < 800; ++i) {
    if (i == 400) controller.SetTarget(Hand::kRight, Vector3d(0.02, -0.03, 0.72));  // inside the body
    const LoopTick& tick = loop.Tick(0.005 * i, i % 50 != 0);
    near_ticks += loop.result().yellow_pairs.empty() ? 0 : 1;
    (void)tick;
  }
  EXPECT_EQ(counter.Stop(), 0) << "ControlLoop::Tick allocated";
  EXPECT_GT(near_ticks, 0) << "the run must exercise collision avoidance, not only the green zone";
  EXPECT_GT(loop.q_stepped()[Humanoid().JointIndex("heel_x")], 0.0) << "and walking";
}

TEST(ControlLoopAllocation, TheCounterSeesAnAllocation) {
  testing::AllocationCounter counter(/*eigen_guard=*/false);
  Eigen::VectorXd v = Eigen::VectorXd::Ones(100);
  EXPECT_GE(counter.Stop(), 1) << "the counter must see Eigen's heap allocations";
  EXPECT_EQ(v.sum(), 100.0);
}

}  // namespace
}  // namespace pointguard::robot_sim
