// `pointguard reach [--model M] [--goals N] [--seed S] [--mode LIST] --out DIR`: the reaching
// benchmark on goal pairs the model can reach by construction (robot_sim/reach_benchmark.h).
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/pipeline/run_config.h"
#include "pointguard/app/reach_report.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace {

namespace app = pointguard::app;
namespace control = pointguard::control;
namespace robot_sim = pointguard::robot_sim;

struct ReachCommandOptions {
  std::string out = "out/reach";
  std::string model;
  std::string modes;  // comma-separated, or "all"
  std::string set;    // "", "free", "near-body"
  std::string config_file;  // run-config YAML; only its controller section applies
  std::int64_t goals = 1000;
  std::uint64_t seed = 11;
  bool no_plots = false;
};

std::vector<control::AvoidanceMode> ParseModes(const std::string& text) {
  std::vector<control::AvoidanceMode> modes;
  if (text.empty()) return modes;
  if (text == "all") return {control::AvoidanceMode::kQp, control::AvoidanceMode::kMultiPair, control::AvoidanceMode::kPaper};  // the default first
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    control::AvoidanceMode mode{};
    if (!control::ParseAvoidanceMode(item, mode)) {
      throw std::runtime_error("--mode: '" + item + "' is not 'paper', 'multi-pair', 'qp' or 'all'");
    }
    if (std::find(modes.begin(), modes.end(), mode) != modes.end()) {
      throw std::runtime_error("--mode: '" + item + "' is listed twice");
    }
    modes.push_back(mode);
  }
  if (modes.empty()) throw std::runtime_error("--mode: '" + text + "' names no mode");
  return modes;
}

int RunReachCommand(const ReachCommandOptions& o) {
  const std::filesystem::path model_path = o.model.empty() ? robot_sim::DefaultRobotModelPath() : std::filesystem::path(o.model);
  const control::RobotModel model = robot_sim::LoadRobotModel(model_path);
  app::RunConfig run_config;
  run_config.controller = control::ControllerConfig::FromModel(model);
  if (!o.config_file.empty()) app::ApplyRunConfigFile(o.config_file, run_config);
  const control::ControllerConfig& config = run_config.controller;
  app::ReachOptions options;
  options.goals = o.goals;
  options.seed = o.seed;
  options.modes = ParseModes(o.modes);
  options.plots = !o.no_plots;
  if (o.set == "free") options.only_set = robot_sim::GoalSet::kFree;
  if (o.set == "near-body") options.only_set = robot_sim::GoalSet::kNearBody;
  const nlohmann::json s = app::RunReachBenchmark(model, config, options, o.out);

  std::cout << "reach: " << s["goals"] << " goal pairs on " << model.name() << " (seed " << o.seed << ")\n";
  const auto mm = [](const nlohmann::json& metres) { return 1e3 * metres.get<double>(); };
  for (const auto& [mode, m] : s["modes"].items()) {
    std::cout << std::fixed << std::setprecision(1) << "  " << mode << ": success " << 100.0 * m["success_rate"].get<double>()
              << " % (free " << m["free"]["reached"] << "/" << m["free"]["goals"] << ", near-body " << m["near_body"]["reached"]
              << "/" << m["near_body"]["goals"] << "), time to reach median " << std::setprecision(2)
              << m["time_to_reach_s"]["median"].get<double>() << " s, final error median " << mm(m["final_error_m"]["median"])
              << " mm, p95 " << mm(m["final_error_m"]["p95"]) << " mm; penetrations " << m["penetrations"] << ", nan "
              << m["nan_count"] << ", joint-limit violations " << m["joint_limit_violations"] << ", min distance "
              << mm(m["min_distance_m"]) << " mm\n";
  }
  std::cout << "  " << o.out << "/summary.json, " << o.out << "/trials.csv"
            << (o.no_plots ? "" : ", " + o.out + "/final_error.png") << "\n";
  for (const auto& [mode, m] : s["modes"].items()) {
    if (m["penetrations"] != 0 || m["nan_count"] != 0 || m["joint_limit_violations"] != 0) {
      std::cerr << "pointguard reach: FAIL: mode " << mode << " was unsafe: " << m["penetrations"] << " ticks with penetration, "
                << m["nan_count"] << " NaN, " << m["joint_limit_violations"] << " joint-limit violations\n";
      return 1;
    }
  }
  return 0;
}

const bool kReachRegistered = app::RegisterCommand(
    "reach", "reaching benchmark: success on goal pairs the robot can reach, per avoidance mode", [](CLI::App& cmd) {
      auto o = std::make_shared<ReachCommandOptions>();
      cmd.add_option("--out", o->out, "output directory for summary.json, trials.csv and final_error.png")
          ->capture_default_str();
      cmd.add_option("--model", o->model, "robot model YAML (default: robot_sim/models/humanoid.yaml)");
      cmd.add_option("--goals", o->goals, "goal pairs, half free and half near the body (free first)")
          ->check(CLI::Range(std::int64_t{1}, std::int64_t{1000000}))
          ->capture_default_str();
      cmd.add_option("--seed", o->seed, "goal k of a set uses seed + k; rerun one with --goals 1 --set SET --seed <it>")
          ->capture_default_str();
      cmd.add_option("--mode", o->modes, "avoidance modes on the same goals: 'paper', 'multi-pair', 'qp', a comma list or 'all' "
                                          "(default: the controller's mode, qp, or --config's)");
      cmd.add_option("--set", o->set, "draw every goal from one set")->check(CLI::IsMember({"free", "near-body"}));
      cmd.add_option("--config", o->config_file, "YAML whose controller section overrides the model's parameters "
                                                 "(docs/run.md); --mode still picks the modes")
          ->check(CLI::ExistingFile);
      cmd.add_flag("--no-plots", o->no_plots, "do not write final_error.png");
      return [o] { return RunReachCommand(*o); };
    });

}  // namespace
