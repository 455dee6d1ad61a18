// Kinematics per control tick (goal: median <= 2 us for forward kinematics plus every
// Jacobian one step needs): the two hand-tip Jacobians of the reaching task (3 x 21 each) and
// the closest pair's avoidance Jacobian J_y = n^T (J_p1 - J_p2), over the 8 avoidance joints
// (Eq. 2) and over all 21 joints (the xi_ca gradient of Eq. 13).
#include <random>
#include <vector>

#include "control_bench_reporter.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace {

using namespace pointguard::control;

constexpr int kConfigurations = 64;

const RobotModel& Humanoid() {
  static const RobotModel model = pointguard::robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) +
                                                                       "/robot_sim/models/humanoid.yaml");
  return model;
}

// Random configurations with their closest pair, found before timing.
struct Inputs {
  Inputs() {
    const RobotModel& model = Humanoid();
    KinematicsWorkspace ws(model);
    CollisionWorld world(model);
    CollisionReport report;
    std::mt19937_64 rng(3);
    for (int i = 0; i < kConfigurations; ++i) {
      Eigen::VectorXd q(model.num_joints());
      for (int j = 0; j < model.num_joints(); ++j) {
        q[j] = std::uniform_real_distribution<double>(model.joint(j).lower, model.joint(j).upper)(rng);
      }
      ForwardKinematics(model, q, ws);
      world.UpdatePoses(ws);
      world.Evaluate(0.0, report);
      configurations.push_back(q);
      closest.push_back(report.closest);
    }
  }
  std::vector<Eigen::VectorXd> configurations;
  std::vector<SegmentDistance> closest;
};

void BM_ForwardKinematics(benchmark::State& state) {
  const RobotModel& model = Humanoid();
  const Inputs inputs;
  KinematicsWorkspace ws(model);
  size_t i = 0;
  for (auto _ : state) {
    ForwardKinematics(model, inputs.configurations[i], ws);
    benchmark::DoNotOptimize(ws.X_WL(model.num_joints() - 1));
    i = (i + 1) % kConfigurations;
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_ForwardKinematicsAndStepJacobians(benchmark::State& state) {
  const RobotModel& model = Humanoid();
  const Inputs inputs;
  KinematicsWorkspace ws(model);
  const BodyPoint& right = model.points()[static_cast<size_t>(model.PointIndex("r_hand_tip"))];
  const BodyPoint& left = model.points()[static_cast<size_t>(model.PointIndex("l_hand_tip"))];
  Eigen::Matrix3Xd J_right(3, model.num_joints()), J_left(3, model.num_joints());
  Eigen::RowVectorXd J_y_avoidance(static_cast<Eigen::Index>(model.avoidance_joints().size()));
  Eigen::RowVectorXd J_y_all(model.num_joints());
  size_t i = 0;
  for (auto _ : state) {
    ForwardKinematics(model, inputs.configurations[i], ws);
    PointJacobian(model, ws, right.link, ws.PointInWorld(right), J_right);
    PointJacobian(model, ws, left.link, ws.PointInWorld(left), J_left);
    const SegmentDistance& c = inputs.closest[i];
    RelativeNormalJacobian(model, ws, c.link_a, c.p_WA, c.link_b, c.p_WB, c.nhat_BA_W, model.avoidance_joints(),
                           J_y_avoidance);
    RelativeNormalJacobian(model, ws, c.link_a, c.p_WA, c.link_b, c.p_WB, c.nhat_BA_W, model.all_joints(), J_y_all);
    benchmark::DoNotOptimize(J_right.data());
    benchmark::DoNotOptimize(J_left.data());
    benchmark::DoNotOptimize(J_y_avoidance.data());
    benchmark::DoNotOptimize(J_y_all.data());
    benchmark::ClobberMemory();
    i = (i + 1) % kConfigurations;
  }
}
BENCHMARK(BM_ForwardKinematicsAndStepJacobians);

}  // namespace

int main(int argc, char** argv) {
  return pointguard::bench::RunWithSummary(argc, argv, [](const pointguard::bench::MedianCollector& c) {
    std::printf("%-58s median %8.1f ns   (no goal)\n", "forward kinematics alone", c.MedianNs("BM_ForwardKinematics"));
    pointguard::bench::PrintGoal("FK + 2 hand Jacobians + J_y (8 and 21 joints)",
                                 c.MedianNs("BM_ForwardKinematicsAndStepJacobians"), 2000.0);
  });
}
