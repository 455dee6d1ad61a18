// Self-distance of the humanoid per control tick: the paper's 28 segment pairs with
// closest-pair selection and the yellow-zone list (goal: median <= 2 us), from link poses to
// the report; and, for comparison, every non-adjacent pair and TALOS at the controller's
// thresholds.
#include <random>
#include <vector>

#include "control_bench_reporter.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/controller_config.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace {

using namespace pointguard::control;

constexpr int kConfigurations = 64;

RobotDescription HumanoidDescription() {
  return pointguard::robot_sim::LoadRobotDescription(std::string(POINTGUARD_SOURCE_DIR) +
                                                     "/robot_sim/models/humanoid.yaml");
}

// Link poses of random configurations, computed before timing (FK is measured on its own).
struct Postures {
  explicit Postures(const RobotModel& model) {
    std::mt19937_64 rng(5);
    for (int i = 0; i < kConfigurations; ++i) {
      Eigen::VectorXd q(model.num_joints());
      for (int j = 0; j < model.num_joints(); ++j) {
        q[j] = std::uniform_real_distribution<double>(model.joint(j).lower, model.joint(j).upper)(rng);
      }
      workspaces.emplace_back(model);
      ForwardKinematics(model, q, workspaces.back());
    }
  }
  std::vector<KinematicsWorkspace> workspaces;
};

// `controller_thresholds`: evaluate as Controller::Step does (near() to d_safe, the further
// primitive pairs of multi-capsule segments to d_a), not to d_a alone.
void Run(benchmark::State& state, const RobotModel& model, bool controller_thresholds = false) {
  const Postures postures(model);
  CollisionWorld world(model);
  CollisionReport report(static_cast<int>(model.collision_pairs().size()));
  size_t i = 0;
  int near = 0;
  for (auto _ : state) {
    world.UpdatePoses(postures.workspaces[i]);
    if (controller_thresholds) {
      world.Evaluate(ControllerConfig{}.d_safe, report, model.parameters().d_a);
    } else {
      world.Evaluate(model.parameters().d_a, report);
    }
    benchmark::DoNotOptimize(report.closest.distance);
    near += static_cast<int>(report.near().size());
    i = (i + 1) % kConfigurations;
  }
  state.counters["pairs"] = static_cast<double>(model.collision_pairs().size());
  state.counters["near/tick"] = static_cast<double>(near) / static_cast<double>(state.iterations());
}

void BM_PaperPairs_ClosestPair(benchmark::State& state) {
  static const RobotModel model(HumanoidDescription());
  Run(state, model);
}
BENCHMARK(BM_PaperPairs_ClosestPair);

void BM_AllNonAdjacentPairs_ClosestPair(benchmark::State& state) {
  static const RobotModel model = [] {
    RobotDescription d = HumanoidDescription();
    d.pair_selection = PairSelection::kAllNonAdjacent;
    return RobotModel(d);
  }();
  Run(state, model);
}
BENCHMARK(BM_AllNonAdjacentPairs_ClosestPair);

// TALOS (robot_sim/robots/talos/talos.yaml): fitted multi-capsule links and its SRDF-filtered
// pairs, at the controller's thresholds.
void BM_Talos_ControllerThresholds(benchmark::State& state) {
  static const RobotModel model(pointguard::robot_sim::LoadRobotDescription(
      std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/robots/talos/talos.yaml"));
  Run(state, model, true);
}
BENCHMARK(BM_Talos_ControllerThresholds);

}  // namespace

int main(int argc, char** argv) {
  return pointguard::bench::RunWithSummary(argc, argv, [](const pointguard::bench::MedianCollector& c) {
    pointguard::bench::PrintGoal("paper's 28 pairs, poses + closest pair + yellow list",
                                 c.MedianNs("BM_PaperPairs_ClosestPair"), 2000.0);
    std::printf("%-58s median %8.1f ns   (no goal)\n", "all non-adjacent pairs, same work",
                c.MedianNs("BM_AllNonAdjacentPairs_ClosestPair"));
    std::printf("%-58s median %8.1f ns   (no goal)\n", "talos, pairs to d_safe + primitive pairs to d_a",
                c.MedianNs("BM_Talos_ControllerThresholds"));
  });
}
