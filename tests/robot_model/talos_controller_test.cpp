// The controller on the imported TALOS: it constructs (its collision world sized from the
// model's 33 segments), and 2 s of reaching for two targets in front of the chest stay finite,
// clear of contact, inside every limit and without a heap allocation.
#include <gtest/gtest.h>

#include "pointguard/control/controller.h"
#include "support/allocation_counter.h"
#include "talos_fixture.h"

namespace pointguard::robot_model {
namespace {

TEST(TalosController, ConstructsAndStepsWithinLimits) {
  const control::RobotModel model(testing::Talos().description);
  control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  control::Controller controller(model, config);
  Eigen::VectorXd q = model.rest_configuration();
  const control::StepResult& first = controller.Step(q);
  ASSERT_EQ(first.status, control::StepStatus::kOk);
  EXPECT_GT(first.d, model.parameters().d_a) << first.closest_a << " / " << first.closest_b;
  // Chest height is about 1.3 m above the floor; targets 0.4 m ahead, 0.2 m to each side.
  controller.SetTarget(control::Hand::kRight, {0.45, -0.2, 1.2});
  controller.SetTarget(control::Hand::kLeft, {0.45, 0.2, 1.2});
  double min_d = first.d;
  // The 200 Hz step on TALOS allocates nothing either (its world is sized once, from the model).
  ::pointguard::testing::AllocationCounter counter;
  for (int tick = 0; tick < 400; ++tick) {
    const control::StepResult& r = controller.Step(q);
    ASSERT_EQ(r.status, control::StepStatus::kOk) << "tick " << tick;
    ASSERT_TRUE(r.qdot.allFinite());
    min_d = std::min(min_d, r.d);
    q += config.dt * r.qdot;
  }
  EXPECT_EQ(counter.Stop(), 0) << "heap allocations in 400 steps";
  for (int j = 0; j < model.num_joints(); ++j) {
    EXPECT_GE(q[j], model.joint(j).lower - 1e-9) << model.joint(j).name;
    EXPECT_LE(q[j], model.joint(j).upper + 1e-9) << model.joint(j).name;
  }
  EXPECT_GT(min_d, 0.0) << "a checked pair penetrated";
  const control::StepResult& last = controller.result();
  EXPECT_LT(last.error_m[0], 0.1);
  EXPECT_LT(last.error_m[1], 0.1);
  RecordProperty("error_right_m", std::to_string(last.error_m[0]));
  RecordProperty("error_left_m", std::to_string(last.error_m[1]));
  RecordProperty("min_d_m", std::to_string(min_d));
}

}  // namespace
}  // namespace pointguard::robot_model
