// `pointguard scenario NAME|FILE [--out DIR]`: the paper's experiments (or a scenario YAML file,
// robot_sim/scenarios/example.yaml), headless and in lockstep.
// `--list` names them; `--random N --seed S` runs the random safety campaign.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/scenario_report.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/scenario.h"
#include "pointguard/robot_sim/scenario_file.h"

namespace {

namespace control = pointguard::control;
namespace robot_sim = pointguard::robot_sim;

struct ScenarioOptions {
  std::string name;
  std::string out = "out/scenario";
  std::string model;
  std::string mode;
  std::string gaze_capsules;  // "", "on", "off"
  bool list = false;
  std::int64_t random = 0;
  std::uint64_t seed = 1;
};

int RunScenarioCommand(const ScenarioOptions& o) {
  if (o.list) {
    for (const robot_sim::ScenarioInfo& info : robot_sim::ScenarioCatalog()) {
      std::cout << info.name << "  " << info.summary << "\n";
    }
    return 0;
  }
  const std::filesystem::path model_path = o.model.empty() ? robot_sim::DefaultRobotModelPath() : std::filesystem::path(o.model);
  const control::RobotModel model = robot_sim::LoadRobotModel(model_path);
  control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  if (!o.mode.empty() && !control::ParseAvoidanceMode(o.mode, config.mode)) {
    throw std::runtime_error("--mode: '" + o.mode + "' is not 'paper', 'multi-pair' or 'qp'");
  }
  if (o.random > 0) {
    if (!o.name.empty()) {
      throw std::runtime_error("--random: the campaign draws its own trials; it takes no scenario ('" + o.name + "')");
    }
    const nlohmann::json s = pointguard::app::RunCampaign(model, config, o.random, o.seed, o.out);
    std::cout << "campaign: " << s["trials"] << " trials (seed " << o.seed << ", mode " << s["mode"].get<std::string>()
              << "), " << s["ticks"] << " ticks\n"
              << "  penetrations " << s["penetrations"] << ", nan " << s["nan_count"] << ", joint-limit violations "
              << s["joint_limit_violations"] << ", min distance " << s["min_distance_m"] << " m\n"
              << "  failing seeds " << s["failing_seeds"].dump() << "\n  " << o.out << "/summary.json\n";
    if (o.random == 1) {
      // One trial is a rerun: its log too, for `pointguard view` and plots.
      const std::string trial_dir = o.out + "/trial";
      pointguard::app::RunScenarioToDirectory(model, robot_sim::MakeRandomTrial(robot_sim::TrialSeed(o.seed, 0), model),
                                              config, trial_dir);
      std::cout << "  " << trial_dir << "/log.csv (the trial)\n";
    }
    if (s["failing_seeds"].empty()) return 0;
    std::cerr << "pointguard scenario: FAIL: " << s["failing_seeds"].size() << " trial(s) unsafe; rerun one with "
              << "--random 1 --seed <seed>\n";
    return 1;
  }
  if (o.name.empty()) throw std::runtime_error("name a scenario (see --list) or a scenario file, or use --random N");
  // A path (an existing file, or anything that looks like one) is a scenario file.
  const bool is_file = std::filesystem::is_regular_file(o.name) || o.name.find('/') != std::string::npos ||
                       o.name.ends_with(".yaml") || o.name.ends_with(".yml");
  robot_sim::ScenarioSpec spec = is_file ? robot_sim::LoadScenarioFile(o.name, model) : robot_sim::MakeScenario(o.name, model);
  if (!o.gaze_capsules.empty()) spec.gaze_capsules = o.gaze_capsules == "on";
  const nlohmann::json s = pointguard::app::RunScenarioToDirectory(model, spec, config, o.out);
  std::cout << "scenario " << spec.name << " (" << s["params"]["mode"].get<std::string>() << "): " << s["ticks"]
            << " ticks, min distance " << s["min_distance_m"] << " m, penetrations " << s["penetrations"] << ", nan "
            << s["nan_count"] << ", joint-limit violations " << s["joint_limit_violations"] << "\n"
            << "  final error right " << s["final_error_m"]["right"] << " m, left " << s["final_error_m"]["left"]
            << " m; step " << s["step_time_us"]["median"] << " us median, " << s["step_time_us"]["p99"] << " us p99\n"
            << "  " << o.out << "/log.csv, " << o.out << "/summary.json\n";
  if (s["penetrations"] == 0 && s["nan_count"] == 0 && s["joint_limit_violations"] == 0) return 0;
  // The exit code says the run was unsafe; say so where errors go, not only in the report above.
  std::cerr << "pointguard scenario: FAIL: " << spec.name << ": " << s["penetrations"] << " ticks with penetration, "
            << s["nan_count"] << " NaN, " << s["joint_limit_violations"] << " joint-limit violations\n";
  return 1;
}

const bool kScenarioRegistered = pointguard::app::RegisterCommand(
    "scenario", "controller-only simulation of a paper experiment, or the random safety campaign", [](CLI::App& cmd) {
      auto o = std::make_shared<ScenarioOptions>();
      cmd.add_option("name", o->name, "scenario name (see --list) or scenario YAML file (robot_sim/scenarios/example.yaml)");
      cmd.add_flag("--list", o->list, "list the built-in scenarios and exit");
      cmd.add_option("--out", o->out, "output directory for log.csv and summary.json")->capture_default_str();
      cmd.add_option("--model", o->model, "robot model YAML (default: robot_sim/models/humanoid.yaml)");
      cmd.add_option("--mode", o->mode, "collision avoidance: 'qp' (default; no blend: the tasks under the dampers), 'multi-pair' (every yellow pair) or 'paper' (closest pair only)");
      cmd.add_option("--gaze-capsules", o->gaze_capsules, "force the occlusion-avoidance gaze capsules on or off")
          ->check(CLI::IsMember({"on", "off"}));
      cmd.add_option("--random", o->random, "run a random campaign of N trials instead of a named scenario")
          ->check(CLI::Range(std::int64_t{0}, std::int64_t{1'000'000}, "TRIALS"));
      cmd.add_option("--seed", o->seed, "campaign seed; trial i uses seed + i, rerun one with --random 1 --seed <it>")
          ->capture_default_str();
      return [o] { return RunScenarioCommand(*o); };
    });

}  // namespace
