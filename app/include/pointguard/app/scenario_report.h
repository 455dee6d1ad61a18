#pragma once
// The I/O side of `pointguard scenario` and `pointguard demo`: runs robot_sim scenarios and
// writes OUT/log.csv (one row per control tick) and OUT/summary.json.
//
// log.csv columns (the contract `pointguard plot` reads): t_ns, tick, d_m, force_mps (the
// virtual force F = k (d_a - d) of Eq. 3; with k in 1/s it is a separation speed), f_d, zone, closest_a, closest_b, err_right_m, err_left_m, then
// hand_{right,left}_{x,y,z}, target_*, reference_*, yellow_pairs, avoid_rows, filter_active,
// filter_correction, gaze_clearance_m, gaze_{right,left}_on, q_<joint> and qdot_<joint>.
// Every value is a deterministic function of the inputs (no wall-clock times), so two
// lockstep runs give the same file byte for byte.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "pointguard/control/controller.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/robot_sim/scenario.h"

namespace pointguard::app {

// summary.json of a finished run: min_distance_m, penetrations, nan_count,
// joint_limit_violations, final_error_m {right, left}, ticks, step_time_us {median, p99, max},
// params {d_a, d_b, k, mode, every gain}, and the scenario's further metrics.
nlohmann::json ScenarioSummaryJson(const robot_sim::ScenarioRun& run);
// The controller's parameters as a JSON object.
nlohmann::json ControllerParamsJson(const control::ControllerConfig& config);
// {"median", "p99", "max"} of samples in microseconds.
nlohmann::json StepTimesJson(std::vector<double> samples_us);

// Runs `spec` to the end; writes out_dir/log.csv and out_dir/summary.json (creating out_dir).
// Returns the summary. Throws std::runtime_error naming a file that cannot be written.
nlohmann::json RunScenarioToDirectory(const control::RobotModel& model, const robot_sim::ScenarioSpec& spec,
                                      const control::ControllerConfig& config, const std::string& out_dir);

// The random campaign: trials TrialSeed(seed, 0 .. trials-1). Writes out_dir/summary.json
// with trials, penetrations, min_distance_m, nan_count, joint_limit_violations, failing_seeds
// (each reruns alone with --random 1 --seed <it>) and step_time_us. Returns the summary.
nlohmann::json RunCampaign(const control::RobotModel& model, const control::ControllerConfig& config,
                           std::int64_t trials, std::uint64_t seed, const std::string& out_dir);

}  // namespace pointguard::app
