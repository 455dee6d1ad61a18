// The full Controller::Step (forward kinematics, every pair, both controllers, blending and
// the safety filter) in both avoidance modes, on the postures of the paper's experiments;
// then the paper vs multi-pair smoothness comparison around closest-pair switches, side by
// side. Goal: median <= 10 us and p99 <= 50 us per Step on one core (the paper's budget is
// 5 ms).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "pointguard/control/controller.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/scenario.h"

namespace {

using namespace pointguard;

const control::RobotModel& Model() {
  static const control::RobotModel model =
      robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml");
  return model;
}

// Records the configurations of a scenario run, so that the benchmark replays real postures
// (green, yellow and orange zones) rather than one easy one.
std::vector<Eigen::VectorXd> Postures(const char* scenario, control::AvoidanceMode mode) {
  control::ControllerConfig config = control::ControllerConfig::FromModel(Model());
  config.mode = mode;
  robot_sim::ScenarioRun run(Model(), robot_sim::MakeScenario(scenario, Model()), config);
  std::vector<Eigen::VectorXd> q;
  while (run.Tick()) q.push_back(run.q_stepped());
  return q;
}

void BM_Step(benchmark::State& state, const char* scenario, control::AvoidanceMode mode) {
  const std::vector<Eigen::VectorXd> postures = Postures(scenario, mode);
  control::ControllerConfig config = control::ControllerConfig::FromModel(Model());
  config.mode = mode;
  control::Controller controller(Model(), config);
  const robot_sim::ScenarioSpec spec = robot_sim::MakeScenario(scenario, Model());
  for (const robot_sim::TargetEvent& e : spec.events) controller.SetTarget(e.hand, e.p_W);
  std::vector<double> samples;
  samples.reserve(postures.size() * 8);
  size_t i = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const control::StepResult& r = controller.Step(postures[i]);
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.qdot.data());
    samples.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    i = (i + 1) % postures.size();
  }
  std::sort(samples.begin(), samples.end());
  state.counters["median_us"] = samples[samples.size() / 2];
  state.counters["p99_us"] = samples[std::min(samples.size() - 1, samples.size() * 99 / 100)];
  state.counters["max_us"] = samples.back();
}

BENCHMARK_CAPTURE(BM_Step, arms_crossing_paper, "arms_crossing", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, arms_crossing_multi, "arms_crossing", control::AvoidanceMode::kMultiPair);
BENCHMARK_CAPTURE(BM_Step, through_body_paper, "trajectory_through_body", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, through_body_multi, "trajectory_through_body", control::AvoidanceMode::kMultiPair);
BENCHMARK_CAPTURE(BM_Step, extreme_paper, "extreme_posture", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, extreme_multi, "extreme_posture", control::AvoidanceMode::kMultiPair);

// Peak joint acceleration and jerk within +-50 ms of each closest-pair switch.
void PrintSmoothness() {
  std::printf("\nSmoothness around closest-pair switches (peak over joints, +-10 ticks of each switch)\n");
  std::printf("%-26s %8s %14s %14s | %8s %14s %14s\n", "scenario", "paper:sw", "acc [rad/s2]", "jerk [rad/s3]",
              "multi:sw", "acc [rad/s2]", "jerk [rad/s3]");
  for (const robot_sim::ScenarioInfo& info : robot_sim::ScenarioCatalog()) {
    robot_sim::SwitchSmoothness s[2];
    int k = 0;
    for (const control::AvoidanceMode mode : {control::AvoidanceMode::kPaper, control::AvoidanceMode::kMultiPair}) {
      control::ControllerConfig config = control::ControllerConfig::FromModel(Model());
      config.mode = mode;
      robot_sim::ScenarioRun run(Model(), robot_sim::MakeScenario(info.name, Model()), config);
      run.RunToEnd();
      s[k++] = robot_sim::SmoothnessAroundSwitches(run.metrics());
    }
    std::printf("%-26s %8lld %14.1f %14.0f | %8lld %14.1f %14.0f\n", info.name, static_cast<long long>(s[0].switches),
                s[0].peak_acceleration, s[0].peak_jerk, static_cast<long long>(s[1].switches), s[1].peak_acceleration,
                s[1].peak_jerk);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  PrintSmoothness();
  return 0;
}
