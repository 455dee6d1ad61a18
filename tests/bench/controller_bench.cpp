// The full Controller::Step (forward kinematics, every pair, both controllers, blending and
// the safety filter) in the three avoidance modes, on the postures of the paper's experiments;
// then the paper vs multi-pair smoothness comparison around closest-pair switches, side by
// side. The same Step on TALOS (robot_sim/robots/talos/talos.yaml: 18 dof, 33 segments, 214
// SRDF-filtered pairs), on the same scenarios scaled to its body. Goals per Step on one core:
// the native humanoid median <= 10 us (paper mode <= 5 us, qp <= 20 us) and p99 <= 50 us; TALOS
// median <= 20 us. The paper's budget is 5 ms.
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

constexpr const char* kHumanoid = "humanoid";
constexpr const char* kTalos = "talos";

const control::RobotModel& Model(const std::string& robot = kHumanoid) {
  static const control::RobotModel humanoid =
      robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml");
  if (robot == kHumanoid) return humanoid;
  static const control::RobotModel talos =
      robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/robots/talos/talos.yaml");
  return talos;
}

// Records the configurations of a scenario run, so that the benchmark replays real postures
// (green, yellow and orange zones) rather than one easy one.
std::vector<Eigen::VectorXd> Postures(const char* robot, const char* scenario, control::AvoidanceMode mode) {
  control::ControllerConfig config = control::ControllerConfig::FromModel(Model(robot));
  config.mode = mode;
  robot_sim::ScenarioRun run(Model(robot), robot_sim::MakeScenario(scenario, Model(robot)), config);
  std::vector<Eigen::VectorXd> q;
  while (run.Tick()) q.push_back(run.q_stepped());
  return q;
}

constexpr std::array kModes = {control::AvoidanceMode::kPaper, control::AvoidanceMode::kMultiPair,
                               control::AvoidanceMode::kQp};
constexpr std::array<const char*, 3> kModeLabels = {"paper", "multi", "qp"};
size_t ModeIndex(control::AvoidanceMode mode) {
  return static_cast<size_t>(std::find(kModes.begin(), kModes.end(), mode) - kModes.begin());
}

// Step times (us) of the last run of each benchmark, by scenario and mode (kModes' order).
using ModeSamples = std::array<std::vector<double>, kModes.size()>;
std::map<std::string, ModeSamples>& Samples() {
  static std::map<std::string, ModeSamples> samples;
  return samples;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

void BM_Step(benchmark::State& state, const char* robot, const char* scenario, control::AvoidanceMode mode) {
  const control::RobotModel& model = Model(robot);
  const std::vector<Eigen::VectorXd> postures = Postures(robot, scenario, mode);
  control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  config.mode = mode;
  control::Controller controller(model, config);
  const robot_sim::ScenarioSpec spec = robot_sim::MakeScenario(scenario, model);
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
  Samples()[std::string(robot) + " " + scenario][ModeIndex(mode)] = std::move(samples);
}

// The goals, side by side for the three modes: median and p99 of the wall time of one Step.
void PrintStepTimes() {
  // us; humanoid by mode (kModes' order), then TALOS in every mode.
  constexpr std::array<double, kModes.size()> kMedianGoal = {5.0, 10.0, 20.0};
  constexpr double kP99Goal = 50.0, kTalosMedianGoal = 20.0;
  std::printf("\nFull Controller::Step wall time [us] (goals: humanoid median <= %.0f paper, %.0f multi-pair, %.0f qp, "
              "p99 <= %.0f; talos median <= %.0f)\n",
              kMedianGoal[0], kMedianGoal[1], kMedianGoal[2], kP99Goal, kTalosMedianGoal);
  std::printf("%-34s", "postures of");
  for (const char* label : kModeLabels) std::printf(" %8s:med %10s |", label, "p99");
  std::printf(" goal\n");
  std::map<std::string, ModeSamples> all;
  auto row = [&](const std::string& name, const ModeSamples& s, bool talos) {
    bool met = true;
    std::printf("%-34s", name.c_str());
    for (size_t k = 0; k < kModes.size(); ++k) {
      const double m = Quantile(s[k], 0.5), p = Quantile(s[k], 0.99);
      const double median_goal = talos ? kTalosMedianGoal : kMedianGoal[k];
      met = met && !s[k].empty() && m <= median_goal && (talos || p <= kP99Goal);
      std::printf(" %12.2f %10.2f |", m, p);
    }
    std::printf(" %s\n", met ? "met" : "NOT met");
  };
  for (const auto& [name, s] : Samples()) {
    const std::string robot = name.substr(0, name.find(' '));
    row(name, s, robot == kTalos);
    for (size_t k = 0; k < kModes.size(); ++k) all[robot][k].insert(all[robot][k].end(), s[k].begin(), s[k].end());
  }
  for (const auto& [robot, s] : all) row(robot + " all", s, robot == kTalos);
}

// Each robot on the same four scenarios, in every mode. target_inside_body: the contact goal's
// search for the closest clear point runs each Step.
void RegisterStepBenchmarks() {
  struct Case {
    const char* label;
    const char* scenario;
  };
  constexpr Case kCases[] = {{"arms_crossing", "arms_crossing"},
                             {"through_body", "trajectory_through_body"},
                             {"extreme", "extreme_posture"},
                             {"inside_body", "target_inside_body"}};
  for (const char* robot : {kHumanoid, kTalos}) {
    for (const Case& c : kCases) {
      for (const control::AvoidanceMode mode : kModes) {
        const std::string name = std::string("BM_Step/") + robot + "_" + c.label + "_" + kModeLabels[ModeIndex(mode)];
        benchmark::RegisterBenchmark(name.c_str(), BM_Step, robot, c.scenario, mode);
      }
    }
  }
}

// Peak joint acceleration and jerk within +-50 ms of each closest-pair switch.
void PrintSmoothness() {
  std::printf("\nSmoothness around closest-pair switches (peak over joints, +-10 ticks of each switch)\n");
  std::printf("%-26s", "scenario");
  for (const char* label : kModeLabels) std::printf(" %6s:sw %12s %12s |", label, "acc[rad/s2]", "jerk[rad/s3]");
  std::printf("\n");
  for (const robot_sim::ScenarioInfo& info : robot_sim::ScenarioCatalog()) {
    std::printf("%-26s", info.name);
    for (const control::AvoidanceMode mode : kModes) {
      control::ControllerConfig config = control::ControllerConfig::FromModel(Model());
      config.mode = mode;
      robot_sim::ScenarioRun run(Model(), robot_sim::MakeScenario(info.name, Model()), config);
      run.RunToEnd();
      const robot_sim::SwitchSmoothness s = robot_sim::SmoothnessAroundSwitches(run.metrics());
      std::printf(" %9lld %12.1f %12.0f |", static_cast<long long>(s.switches), s.peak_acceleration, s.peak_jerk);
    }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  RegisterStepBenchmarks();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  PrintStepTimes();
  PrintSmoothness();
  return 0;
}
