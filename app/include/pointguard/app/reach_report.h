#pragma once
// The I/O side of `pointguard reach`: runs the reaching benchmark (robot_sim/reach_benchmark.h)
// for one or more avoidance modes on the same goals and writes
//   OUT/summary.json  the first mode's results at the top level, every mode under "modes";
//   OUT/trials.csv    one row per trial and mode;
//   OUT/final_error.png  the histogram of final tip errors, one curve per mode.
// Nothing in it depends on wall-clock time: two runs with one seed write identical files.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pointguard/control/controller.h"
#include "pointguard/robot_sim/reach_benchmark.h"

namespace pointguard::app {

struct ReachOptions {
  std::int64_t goals = 1000;  // split between the free and near-body sets, free first
  std::uint64_t seed = 11;
  std::vector<control::AvoidanceMode> modes;  // empty: the config's mode
  std::optional<robot_sim::GoalSet> only_set;  // all goals from one set
  robot_sim::ReachCriteria criteria;
  bool plots = true;
};

// summary.json's block for one mode's trials: goals, success_rate, free, near_body,
// time_to_reach_s, final_error_m, outcomes, penetrations, nan_count, joint_limit_violations,
// min_distance_m, peak joint acceleration and jerk.
nlohmann::json ReachSummaryJson(const std::vector<robot_sim::ReachTrial>& trials);

// Draws the goals, runs every mode on them and writes out_dir. Returns summary.json.
nlohmann::json RunReachBenchmark(const control::RobotModel& model, const control::ControllerConfig& config,
                                 const ReachOptions& options, const std::string& out_dir);

}  // namespace pointguard::app
