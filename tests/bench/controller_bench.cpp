// The full Controller::Step (forward kinematics, every pair, both controllers, blending and
// the safety filter) in both avoidance modes, on the postures of the paper's experiments;
// then the paper vs multi-pair smoothness comparison around closest-pair switches, side by
// side. Goal: median <= 10 us and p99 <= 50 us per Step on one core (the paper's budget is
// 5 ms).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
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

// Step times (us) of the last run of each benchmark, by scenario and mode (0 paper, 1 multi-pair).
std::map<std::string, std::array<std::vector<double>, 2>>& Samples() {
  static std::map<std::string, std::array<std::vector<double>, 2>> samples;
  return samples;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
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
  state.counters["median_us"] = Quantile(samples, 0.5);
  state.counters["p99_us"] = Quantile(samples, 0.99);
  state.counters["max_us"] = Quantile(samples, 1.0);
  Samples()[scenario][mode == control::AvoidanceMode::kPaper ? 0 : 1] = std::move(samples);
}

// The goal, side by side for both modes: median and p99 of the wall time of one Step.
void PrintStepTimes() {
  constexpr double kMedianGoal = 10.0, kP99Goal = 50.0;  // us
  std::printf("\nFull Controller::Step wall time [us] (goal: median <= %.0f, p99 <= %.0f in both modes)\n", kMedianGoal,
              kP99Goal);
  std::printf("%-26s %10s %10s | %10s %10s | %s\n", "postures of", "paper:med", "p99", "multi:med", "p99", "goal");
  std::array<std::vector<double>, 2> all;
  auto row = [&](const std::string& name, const std::array<std::vector<double>, 2>& s) {
    bool met = true;
    double m[2], p[2];
    for (int k = 0; k < 2; ++k) {
      m[k] = Quantile(s[static_cast<size_t>(k)], 0.5);
      p[k] = Quantile(s[static_cast<size_t>(k)], 0.99);
      met = met && !s[static_cast<size_t>(k)].empty() && m[k] <= kMedianGoal && p[k] <= kP99Goal;
    }
    std::printf("%-26s %10.2f %10.2f | %10.2f %10.2f | %s\n", name.c_str(), m[0], p[0], m[1], p[1], met ? "met" : "NOT met");
  };
  for (const auto& [scenario, s] : Samples()) {
    row(scenario, s);
    for (size_t k = 0; k < 2; ++k) all[k].insert(all[k].end(), s[k].begin(), s[k].end());
  }
  row("all", all);
}

BENCHMARK_CAPTURE(BM_Step, arms_crossing_paper, "arms_crossing", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, arms_crossing_multi, "arms_crossing", control::AvoidanceMode::kMultiPair);
BENCHMARK_CAPTURE(BM_Step, through_body_paper, "trajectory_through_body", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, through_body_multi, "trajectory_through_body", control::AvoidanceMode::kMultiPair);
BENCHMARK_CAPTURE(BM_Step, extreme_paper, "extreme_posture", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, extreme_multi, "extreme_posture", control::AvoidanceMode::kMultiPair);
// A goal inside the body: the contact goal's search for the closest clear point runs each Step.
BENCHMARK_CAPTURE(BM_Step, inside_body_paper, "target_inside_body", control::AvoidanceMode::kPaper);
BENCHMARK_CAPTURE(BM_Step, inside_body_multi, "target_inside_body", control::AvoidanceMode::kMultiPair);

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
  PrintStepTimes();
  PrintSmoothness();
  return 0;
}
