// Tests of the kinematic simulator (robot_sim/kinematic_sim.h).
#include <gtest/gtest.h>

#include <cmath>

#include "pointguard/robot_sim/kinematic_sim.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "support/robot_files.h"

namespace pointguard::robot_sim {
namespace {

using ::pointguard::testing::Humanoid;

TEST(KinematicSim, IntegratesVelocitiesAtTheControlPeriod) {
  KinematicSim sim(Humanoid(), 0.005);
  const int j = Humanoid().JointIndex("r_elbow");
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(Humanoid().num_joints());
  qdot[j] = -1.0;
  const double q0 = sim.q()[j];
  for (int i = 0; i < 10; ++i) sim.Integrate(qdot);
  EXPECT_NEAR(sim.q()[j], q0 - 0.05, 1e-12);
  EXPECT_EQ(sim.tick(), 10);
  EXPECT_EQ(sim.time_ns(), 50'000'000);
  EXPECT_EQ(sim.counters().velocity_clamps, 0);
  EXPECT_EQ(sim.counters().position_clamps, 0);
}

TEST(KinematicSim, ClampsAndCountsVelocityAndPositionLimits) {
  const control::RobotModel& model = Humanoid();
  KinematicSim sim(model, 0.005);
  const int j = model.JointIndex("r_elbow");
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(model.num_joints());
  qdot[j] = 100.0;  // far above the 2.5 rad/s limit, towards the upper limit 0
  sim.Integrate(qdot);
  EXPECT_EQ(sim.counters().velocity_clamps, 1);
  EXPECT_NEAR(sim.qdot()[j], model.velocity_limits()[j], 1e-12);
  for (int i = 0; i < 100; ++i) sim.Integrate(qdot);
  EXPECT_EQ(sim.q()[j], model.upper_limits()[j]) << "the elbow must stop at its limit";
  EXPECT_GT(sim.counters().position_clamps, 0);
  qdot[j] = std::nan("");
  sim.Integrate(qdot);
  EXPECT_EQ(sim.counters().non_finite, 1);
  EXPECT_TRUE(sim.q().allFinite());
}

}  // namespace
}  // namespace pointguard::robot_sim
