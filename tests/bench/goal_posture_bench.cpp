// The goal-posture search's cost (control/goal_posture.h): one DirectWayReaches and one Search
// per far goal pair, from the rest posture, on the reaching benchmark's goals
// (robot_sim/reach_benchmark.h). Both run inside the Step that takes a far goal (the rollout
// also every 0.1 s on a path), so their time is that Step's extra; the 5 ms period is the bound
// that matters.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "control_bench_reporter.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/goal_posture.h"
#include "pointguard/robot_sim/reach_benchmark.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace {

using namespace pointguard;

const control::RobotModel& Model(const std::string& file) {
  static std::vector<std::unique_ptr<control::RobotModel>> models;
  models.push_back(std::make_unique<control::RobotModel>(robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/" + file)));
  return *models.back();
}

// 32 of the reaching benchmark's goal pairs of one set, and a search sized for the model.
struct Fixture {
  Fixture(const char* file, robot_sim::GoalSet set)
      : model(Model(file)),
        config(control::ControllerConfig::FromModel(model)),
        search(model, control::GoalPostureOptions{.clearance_m = config.d_b, .path_clearance_m = config.d_a}),
        rest(model.rest_configuration()) {
    const robot_sim::ReachSetup setup(model, config);
    for (std::uint64_t seed = 11; seed < 11 + 32; ++seed) goals.push_back(setup.SampleGoal(set, seed));
  }
  const control::RobotModel& model;
  const control::ControllerConfig config;
  control::GoalPostureSearch search;
  const control::JointVector rest;
  std::vector<robot_sim::ReachGoal> goals;
};

void BM_GoalPostureSearch(benchmark::State& state, const char* file, robot_sim::GoalSet set) {
  Fixture f(file, set);
  control::JointVector q_goal;
  size_t i = 0;
  std::int64_t found = 0, evaluations = 0;
  for (auto _ : state) {
    found += f.search.Search(f.rest, f.goals[i].p_W, {true, true}, q_goal) ? 1 : 0;
    evaluations += f.search.evaluations();
    benchmark::DoNotOptimize(q_goal.data());
    i = (i + 1) % f.goals.size();
  }
  state.counters["found"] = benchmark::Counter(static_cast<double>(found), benchmark::Counter::kAvgIterations);
  state.counters["evaluations"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kAvgIterations);
}

void BM_DirectWayReaches(benchmark::State& state, const char* file, robot_sim::GoalSet set) {
  Fixture f(file, set);
  size_t i = 0;
  std::int64_t reaches = 0, evaluations = 0;
  for (auto _ : state) {
    reaches += f.search.DirectWayReaches(f.rest, f.goals[i].p_W, {true, true}) ? 1 : 0;
    evaluations += f.search.evaluations();
    i = (i + 1) % f.goals.size();
  }
  state.counters["reaches"] = benchmark::Counter(static_cast<double>(reaches), benchmark::Counter::kAvgIterations);
  state.counters["evaluations"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kAvgIterations);
}
BENCHMARK_CAPTURE(BM_DirectWayReaches, humanoid_free, "robot_sim/models/humanoid.yaml", robot_sim::GoalSet::kFree)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DirectWayReaches, humanoid_near_body, "robot_sim/models/humanoid.yaml", robot_sim::GoalSet::kNearBody)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DirectWayReaches, talos_free, "robot_sim/robots/talos/talos.yaml", robot_sim::GoalSet::kFree)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_CAPTURE(BM_GoalPostureSearch, humanoid_free, "robot_sim/models/humanoid.yaml", robot_sim::GoalSet::kFree)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_GoalPostureSearch, humanoid_near_body, "robot_sim/models/humanoid.yaml", robot_sim::GoalSet::kNearBody)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_GoalPostureSearch, talos_free, "robot_sim/robots/talos/talos.yaml", robot_sim::GoalSet::kFree)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return pointguard::bench::RunWithSummary(argc, argv, [](const pointguard::bench::MedianCollector& c) {
    for (const char* name : {"BM_DirectWayReaches/humanoid_free", "BM_DirectWayReaches/humanoid_near_body",
                             "BM_DirectWayReaches/talos_free", "BM_GoalPostureSearch/humanoid_free",
                             "BM_GoalPostureSearch/humanoid_near_body", "BM_GoalPostureSearch/talos_free"}) {
      pointguard::bench::PrintGoal(name, c.MedianNs(name), 5e6);  // within the Step's 5 ms period
    }
  });
}
