#include "pointguard/app/scenario_report.h"

#include <algorithm>
#include <type_traits>
#include <cmath>
#include <filesystem>
#include <limits>

#include "pointguard/app/progress_bar.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/summary.h"

namespace pointguard::app {
namespace {

using control::Hand;

// JSON has no infinity: a distance that was never measured is null.

std::vector<std::string> LogColumns(const control::RobotModel& model) {
  std::vector<std::string> columns = {"t_ns", "tick", "d_m", "force_mps", "f_d", "zone", "closest_a", "closest_b",
                                      "err_right_m", "err_left_m"};
  for (const char* what : {"hand", "target", "reference"}) {
    for (const char* hand : {"right", "left"}) {
      for (const char* axis : {"x", "y", "z"}) columns.push_back(std::string(what) + "_" + hand + "_" + axis);
    }
  }
  for (const char* c : {"yellow_pairs", "avoid_rows", "filter_active", "filter_correction", "gaze_clearance_m",
                        "gaze_right_on", "gaze_left_on", "status"}) {
    columns.emplace_back(c);
  }
  for (const control::Joint& joint : model.joints()) columns.push_back("q_" + joint.name);
  for (const control::Joint& joint : model.joints()) columns.push_back("qdot_" + joint.name);
  return columns;
}

void FillRow(const robot_sim::ScenarioRun& run, LogRow& row) {
  const control::StepResult& r = run.result();
  const robot_sim::TickRecord& rec = run.record();
  std::size_t c = 0;
  row.Set(c++, rec.t_ns);
  row.Set(c++, rec.tick);
  if (std::isfinite(r.d)) {
    row.Set(c++, r.d);
  } else {
    ++c;  // nothing evaluated: empty cell
  }
  row.Set(c++, r.force);
  row.Set(c++, r.f);
  row.Set(c++, control::ZoneName(r.zone));
  row.Set(c++, r.closest_a);
  row.Set(c++, r.closest_b);
  row.Set(c++, r.error_m[0]);
  row.Set(c++, r.error_m[1]);
  for (const auto* points : {&r.p_W_hand, &r.p_W_target, &r.p_W_reference}) {
    for (size_t h = 0; h < 2; ++h) {
      for (int k = 0; k < 3; ++k) row.Set(c++, (*points)[h][k]);
    }
  }
  row.Set(c++, static_cast<std::int64_t>(r.yellow_pairs.size()));
  row.Set(c++, r.num_avoid_rows);
  row.Set(c++, r.filter.active ? 1 : 0);
  row.Set(c++, r.filter.correction);
  if (std::isfinite(rec.clearance_m)) {
    row.Set(c++, rec.clearance_m);
  } else {
    ++c;
  }
  row.Set(c++, r.gaze_capsule_on[0] ? 1 : 0);
  row.Set(c++, r.gaze_capsule_on[1] ? 1 : 0);
  row.Set(c++, control::StepStatusName(r.status));
  const Eigen::VectorXd& q = run.q_stepped();
  for (Eigen::Index j = 0; j < q.size(); ++j) row.Set(c++, q[j]);
  for (Eigen::Index j = 0; j < r.qdot.size(); ++j) row.Set(c++, r.qdot[j]);
}

}  // namespace

nlohmann::json StepTimesJson(std::vector<double> samples_us) {
  if (samples_us.empty()) return {{"median", 0.0}, {"p99", 0.0}, {"max", 0.0}};
  std::sort(samples_us.begin(), samples_us.end());
  auto quantile = [&](double q) {
    const auto i = static_cast<size_t>(std::ceil(q * static_cast<double>(samples_us.size()))) - 1;
    return samples_us[std::min(i, samples_us.size() - 1)];
  };
  return {{"median", quantile(0.5)}, {"p99", quantile(0.99)}, {"max", samples_us.back()}};
}

nlohmann::json ControllerParamsJson(const control::ControllerConfig& c) {
  nlohmann::json p = nlohmann::json::object();
  control::ControllerConfig::VisitFields(c, [&](const char* name, const auto& value, const control::FieldSpec&) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(value)>, control::AvoidanceMode>) {
      p[name] = control::AvoidanceModeName(value);
    } else {
      p[name] = value;
    }
  });
  return p;
}

nlohmann::json ScenarioSummaryJson(const robot_sim::ScenarioRun& run) {
  const robot_sim::ScenarioMetrics& m = run.metrics();
  const robot_sim::SwitchSmoothness smooth = robot_sim::SmoothnessAroundSwitches(m);
  nlohmann::json s;
  s["scenario"] = run.spec().name;
  s["description"] = run.spec().description;
  if (run.spec().seed != 0) s["seed"] = run.spec().seed;
  s["ticks"] = m.ticks;
  s["duration_s"] = run.spec().duration;
  s["min_distance_m"] = FiniteOrNull(m.min_distance_m);
  s["penetrations"] = m.penetrations;
  s["nan_count"] = m.nan_count;
  s["joint_limit_violations"] = m.joint_limit_violations;
  s["position_clamps"] = m.position_clamps;
  s["velocity_clamps"] = m.velocity_clamps;
  s["invalid_steps"] = m.invalid_steps;
  s["final_error_m"] = {{"right", m.final_error_m[0]}, {"left", m.final_error_m[1]}};
  s["pair_switches"] = m.pair_switches;
  s["peak_joint_acceleration"] = m.peak_joint_acceleration;
  s["peak_joint_jerk"] = m.peak_joint_jerk;
  s["around_switches"] = {{"switches", smooth.switches},
                          {"peak_joint_acceleration", smooth.peak_acceleration},
                          {"peak_joint_jerk", smooth.peak_jerk}};
  s["gaze_capsules"] = run.spec().gaze_capsules;
  s["min_gaze_clearance_m"] = FiniteOrNull(m.min_gaze_clearance_m);
  s["min_object_distance_m"] = FiniteOrNull(m.min_object_distance_m);
  s["step_time_us"] = StepTimesJson(m.step_times_us);
  s["params"] = ControllerParamsJson(run.controller().config());
  return s;
}

nlohmann::json RunScenarioToDirectory(const control::RobotModel& model, const robot_sim::ScenarioSpec& spec,
                                      const control::ControllerConfig& config, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  robot_sim::ScenarioRun run(model, spec, config);
  CsvLogWriter log(out_dir + "/log.csv", LogSchema(LogColumns(model)));
  ProgressBar progress("scenario " + spec.name, static_cast<std::size_t>(run.total_ticks()));
  while (run.Tick()) {
    if (LogRow* row = log.BeginRow()) {
      FillRow(run, *row);
      log.CommitRow();
    }
    progress.Update(static_cast<std::size_t>(run.metrics().ticks));
  }
  log.Close();
  nlohmann::json summary = ScenarioSummaryJson(run);
  WriteJsonFile(out_dir + "/summary.json", summary);
  return summary;
}

nlohmann::json RunCampaign(const control::RobotModel& model, const control::ControllerConfig& config,
                           std::int64_t trials, std::uint64_t seed, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  std::int64_t penetrations = 0, nan_count = 0, violations = 0, invalid = 0, ticks = 0, walking = 0;
  double min_distance = std::numeric_limits<double>::infinity();
  nlohmann::json failing = nlohmann::json::array();
  std::vector<double> step_times;
  double worst_step = 0.0;
  ProgressBar progress("campaign", static_cast<std::size_t>(trials));
  for (std::int64_t i = 0; i < trials; ++i) {
    const std::uint64_t trial_seed = robot_sim::TrialSeed(seed, i);
    const robot_sim::ScenarioSpec spec = robot_sim::MakeRandomTrial(trial_seed, model);
    robot_sim::ScenarioRun run(model, spec, config);
    run.RunToEnd();
    const robot_sim::ScenarioMetrics& m = run.metrics();
    penetrations += m.penetrations;
    nan_count += m.nan_count;
    violations += m.joint_limit_violations;
    invalid += m.invalid_steps;
    ticks += m.ticks;
    walking += spec.walk ? 1 : 0;
    min_distance = std::min(min_distance, m.min_distance_m);
    // Every 7th tick's step time keeps the sample bounded for long campaigns.
    for (size_t k = 0; k < m.step_times_us.size(); k += 7) step_times.push_back(m.step_times_us[k]);
    for (const double t : m.step_times_us) worst_step = std::max(worst_step, t);
    if (m.penetrations > 0 || m.nan_count > 0 || m.joint_limit_violations > 0 || m.invalid_steps > 0) {
      failing.push_back(trial_seed);
    }
    progress.Update(static_cast<std::size_t>(i + 1));
  }
  nlohmann::json s;
  s["trials"] = trials;
  s["seed"] = seed;
  s["mode"] = control::AvoidanceModeName(config.mode);
  s["ticks"] = ticks;
  s["walking_trials"] = walking;
  s["penetrations"] = penetrations;
  s["min_distance_m"] = FiniteOrNull(min_distance);
  s["nan_count"] = nan_count;
  s["joint_limit_violations"] = violations;
  s["invalid_steps"] = invalid;
  s["failing_seeds"] = failing;
  nlohmann::json times = StepTimesJson(step_times);
  times["max"] = worst_step;
  s["step_time_us"] = times;
  s["params"] = ControllerParamsJson(config);
  WriteJsonFile(out_dir + "/summary.json", s);
  return s;
}

}  // namespace pointguard::app
