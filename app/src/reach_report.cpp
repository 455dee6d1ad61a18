#include "pointguard/app/reach_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "pointguard/app/plot/figure.h"
#include "pointguard/app/progress_bar.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/scenario_report.h"

namespace pointguard::app {
namespace {

using robot_sim::GoalSet;
using robot_sim::ReachOutcome;
using robot_sim::ReachTrial;


nlohmann::json SetJson(const robot_sim::ReachStats& stats) {
  return {{"goals", stats.goals}, {"reached", stats.reached}, {"success_rate", stats.success_rate()}};
}

nlohmann::json MedianP95(const std::vector<double>& values) {
  return {{"median", robot_sim::Quantile(values, 0.5)}, {"p95", robot_sim::Quantile(values, 0.95)}};
}

std::string Num(double value) {
  if (!std::isfinite(value)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

void WriteTrialsCsv(const std::string& path, const std::vector<std::pair<control::AvoidanceMode, std::vector<ReachTrial>>>& runs) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << "mode,set,seed,reached,outcome,time_to_reach_s,final_error_right_m,final_error_left_m,closest_a,closest_b,"
         "closest_distance_m,limit_joint,goal_clearance_m,goal_limb_clearance_m,goal_right_x,goal_right_y,goal_right_z,"
         "goal_left_x,goal_left_y,goal_left_z,min_distance_m,penetrations,peak_joint_acceleration,peak_joint_jerk\n";
  for (const auto& [mode, trials] : runs) {
    for (const ReachTrial& t : trials) {
      out << control::AvoidanceModeName(mode) << ',' << robot_sim::GoalSetName(t.goal.set) << ',' << t.goal.seed << ','
          << (t.reached() ? 1 : 0) << ',' << robot_sim::ReachOutcomeName(t.outcome) << ','
          << (t.reached() ? Num(t.time_to_reach_s) : "") << ',' << Num(t.final_error_m[0]) << ','
          << Num(t.final_error_m[1]) << ',' << t.closest_a << ',' << t.closest_b << ',' << Num(t.closest_distance_m)
          << ',' << t.limit_joint << ',' << Num(t.goal.clearance_m) << ',' << Num(t.goal.limb_clearance_m);
      for (const Eigen::Vector3d& p : t.goal.p_W) out << ',' << Num(p.x()) << ',' << Num(p.y()) << ',' << Num(p.z());
      out << ',' << Num(t.min_distance_m) << ',' << t.penetrations << ',' << Num(t.peak_joint_acceleration) << ','
          << Num(t.peak_joint_jerk) << '\n';
    }
  }
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

// Counts of the larger tip error per 2 mm bin up to 60 mm; the last bin holds everything beyond.
void WriteHistogram(const std::string& path, const std::vector<std::pair<control::AvoidanceMode, std::vector<ReachTrial>>>& runs,
                    double tolerance_m) {
  constexpr double kBinMm = 2.0;
  constexpr int kBins = 31;  // 30 bins to 60 mm, then "more"
  const cv::Scalar colours[] = {kBlue, kOrange, kGreen, kVermillion};
  Figure figure{.title = "Reaching benchmark: final tip error (the larger of the two hands)",
                .x_label = "final error [mm] (last bin: 60 mm and more)"};
  Panel& panel = figure.panels.emplace_back(Panel{.y_label = "trials"});
  panel.y_min = 0.0;
  size_t k = 0;
  for (const auto& [mode, trials] : runs) {
    std::vector<double> counts(kBins, 0.0);
    for (const ReachTrial& t : trials) {
      const double mm = 1000.0 * t.max_final_error_m();
      const int bin = std::isfinite(mm) ? std::min(kBins - 1, static_cast<int>(mm / kBinMm)) : kBins - 1;
      counts[static_cast<size_t>(bin)] += 1.0;
    }
    Series series{.label = control::AvoidanceModeName(mode), .color = colours[k++ % 4]};
    for (int b = 0; b < kBins; ++b) {
      series.x.push_back(b * kBinMm);
      series.y.push_back(counts[static_cast<size_t>(b)]);
      series.x.push_back((b + 1) * kBinMm);
      series.y.push_back(counts[static_cast<size_t>(b)]);
    }
    panel.series.push_back(std::move(series));
  }
  figure.events.push_back({.x = 1000.0 * tolerance_m, .label = "tolerance", .color = kGrey});
  figure.x_min = 0.0;
  figure.x_max = kBins * kBinMm;
  WritePng(path, RenderFigure(figure));
}

}  // namespace

nlohmann::json ReachSummaryJson(const std::vector<ReachTrial>& trials) {
  const robot_sim::ReachStats all = robot_sim::CountReached(trials);
  std::vector<double> times, errors, accelerations, jerks;
  std::int64_t penetrations = 0, nan_count = 0, violations = 0;
  double min_distance = std::numeric_limits<double>::infinity();
  nlohmann::json outcomes = nlohmann::json::object();
  for (const ReachOutcome o : {ReachOutcome::kReached, ReachOutcome::kLocalMinimum, ReachOutcome::kJointLimit,
                               ReachOutcome::kTimeout, ReachOutcome::kPenetration}) {
    outcomes[robot_sim::ReachOutcomeName(o)] = 0;
  }
  for (const ReachTrial& t : trials) {
    if (t.reached()) times.push_back(t.time_to_reach_s);
    errors.push_back(t.max_final_error_m());
    accelerations.push_back(t.peak_joint_acceleration);
    jerks.push_back(t.peak_joint_jerk);
    penetrations += t.penetrations;
    nan_count += t.nan_count;
    violations += t.joint_limit_violations;
    min_distance = std::min(min_distance, t.min_distance_m);
    outcomes[robot_sim::ReachOutcomeName(t.outcome)] = outcomes[robot_sim::ReachOutcomeName(t.outcome)].get<int>() + 1;
  }
  nlohmann::json s;
  s["goals"] = all.goals;
  s["success_rate"] = all.success_rate();
  s["free"] = SetJson(robot_sim::CountReached(trials, GoalSet::kFree));
  s["near_body"] = SetJson(robot_sim::CountReached(trials, GoalSet::kNearBody));
  s["time_to_reach_s"] = MedianP95(times);
  s["final_error_m"] = MedianP95(errors);
  s["outcomes"] = outcomes;
  s["penetrations"] = penetrations;
  s["nan_count"] = nan_count;
  s["joint_limit_violations"] = violations;
  s["min_distance_m"] = FiniteOrNull(min_distance);
  s["peak_joint_acceleration"] = {{"median", robot_sim::Quantile(accelerations, 0.5)},
                                  {"max", accelerations.empty() ? 0.0 : *std::max_element(accelerations.begin(), accelerations.end())}};
  s["peak_joint_jerk"] = {{"median", robot_sim::Quantile(jerks, 0.5)},
                          {"max", jerks.empty() ? 0.0 : *std::max_element(jerks.begin(), jerks.end())}};
  return s;
}

nlohmann::json RunReachBenchmark(const control::RobotModel& model, const control::ControllerConfig& config,
                                 const ReachOptions& options, const std::string& out_dir) {
  if (options.goals <= 0) throw std::runtime_error("--goals: " + std::to_string(options.goals) + " must be positive");
  std::filesystem::create_directories(out_dir);
  const std::vector<control::AvoidanceMode> modes = options.modes.empty() ? std::vector{config.mode} : options.modes;

  // The goals, once, shared by every mode: the free set first, then the near-body set.
  const robot_sim::ReachSetup sampler(model, config);
  std::vector<robot_sim::ReachGoal> goals;
  const std::int64_t num_free = options.only_set ? (*options.only_set == GoalSet::kFree ? options.goals : 0)
                                                 : (options.goals + 1) / 2;
  for (std::int64_t k = 0; k < options.goals; ++k) {
    const bool free = k < num_free;
    const std::int64_t index = free ? k : k - num_free;
    goals.push_back(sampler.SampleGoal(free ? GoalSet::kFree : GoalSet::kNearBody, robot_sim::ReachTrialSeed(options.seed, index)));
  }

  std::vector<std::pair<control::AvoidanceMode, std::vector<ReachTrial>>> runs;
  ProgressBar progress("reach", goals.size() * modes.size());
  std::size_t done = 0;
  for (const control::AvoidanceMode mode : modes) {
    control::ControllerConfig c = config;
    c.mode = mode;
    const robot_sim::ReachSetup setup(model, c);
    std::vector<ReachTrial> trials;
    trials.reserve(goals.size());
    for (const robot_sim::ReachGoal& goal : goals) {
      trials.push_back(setup.Run(goal, options.criteria));
      progress.Update(++done);
    }
    runs.emplace_back(mode, std::move(trials));
  }
  progress.Finish();

  nlohmann::json s = ReachSummaryJson(runs.front().second);
  s["mode"] = control::AvoidanceModeName(runs.front().first);
  s["model"] = model.name();
  s["seed"] = options.seed;
  s["criteria"] = {{"tolerance_m", options.criteria.tolerance_m},
                   {"deadline_s", options.criteria.deadline_s},
                   {"hold_s", options.criteria.hold_s},
                   {"stall_speed_mps", options.criteria.stall_speed}};
  nlohmann::json by_mode = nlohmann::json::object();
  for (const auto& [mode, trials] : runs) by_mode[control::AvoidanceModeName(mode)] = ReachSummaryJson(trials);
  s["modes"] = by_mode;
  s["params"] = ControllerParamsJson(config);
  s["params"].erase("mode");  // per mode above
  WriteTrialsCsv(out_dir + "/trials.csv", runs);
  if (options.plots) WriteHistogram(out_dir + "/final_error.png", runs, options.criteria.tolerance_m);
  WriteJsonFile(out_dir + "/summary.json", s);
  return s;
}

}  // namespace pointguard::app
