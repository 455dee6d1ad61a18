#include "pointguard/robot_sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pointguard::robot_sim {
namespace {

// The config with the scenario's gains; checks the spec in the order a reader meets it
// (gains, duration, initial joints), each error naming the scenario and the field.
control::ControllerConfig Checked(const control::RobotModel& model, const ScenarioSpec& spec,
                                  control::ControllerConfig c) {
  for (const auto& [name, value] : spec.gains) {
    if (!c.Set(name, value)) throw std::runtime_error("scenario '" + spec.name + "': gains." + name + ": unknown gain");
  }
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("scenario '" + spec.name + "': " + (spec.gains.empty() ? "" : "with its gains: ") + e.what());
  }
  if (!(spec.duration > 0.0) || !std::isfinite(spec.duration)) {
    throw std::runtime_error("scenario '" + spec.name + "': duration must be positive");
  }
  for (const auto& [name, value] : spec.initial) {
    if (model.FindJoint(name) < 0) throw std::runtime_error("scenario '" + spec.name + "': initial." + name + ": no such joint");
  }
  return c;
}

// Rest, with the spec's initial joints (Checked has found each).
Eigen::VectorXd InitialPosture(const control::RobotModel& model, const ScenarioSpec& spec) {
  Eigen::VectorXd q0 = model.rest_configuration();
  for (const auto& [name, value] : spec.initial) q0[model.FindJoint(name)] = value;
  return q0;
}

ControlLoopOptions LoopOptions(const ScenarioSpec& spec) {
  ControlLoopOptions options;
  options.walk = spec.walk;
  options.measures.line_of_sight = true;
  return options;
}

}  // namespace

ScenarioRun::ScenarioRun(const control::RobotModel& model, const ScenarioSpec& spec,
                         const control::ControllerConfig& config)
    : spec_(spec), config_(Checked(model, spec, config)), loop_(model, config_, InitialPosture(model, spec), LoopOptions(spec)) {
  std::stable_sort(spec_.events.begin(), spec_.events.end(),
                   [](const TargetEvent& a, const TargetEvent& b) { return a.t < b.t; });
  control::Controller& controller = loop_.controller();
  controller.SetGazeCapsulesEnabled(spec.gaze_capsules);
  if (spec.object) {
    if (!controller.AttachObject(spec.object->hand, spec.object->capsule_L)) {
      throw std::runtime_error("scenario '" + spec.name + "': object: the capsule must be finite with a positive radius");
    }
    loop_.MeasureHeldObject(spec.object->hand);
  }
  total_ticks_ = static_cast<std::int64_t>(std::llround(spec.duration / config.dt));
  static_cast<LoopMetrics&>(metrics_) = loop_.metrics();  // the minima start at +inf
  metrics_.step_times_us.reserve(static_cast<size_t>(total_ticks_));
  metrics_.joint_acceleration.reserve(static_cast<size_t>(total_ticks_));
  metrics_.joint_jerk.reserve(static_cast<size_t>(total_ticks_));
}

bool ScenarioRun::Tick() {
  const KinematicSim& sim = loop_.sim();
  if (sim.tick() >= total_ticks_) return false;
  const double t = time();
  while (next_event_ < spec_.events.size() && spec_.events[next_event_].t <= t + 1e-9) {
    const TargetEvent& e = spec_.events[next_event_++];
    if (e.gaze) {
      loop_.controller().SetGazePoint(e.p_W);
    } else {
      loop_.controller().SetTarget(e.hand, e.p_W);
    }
  }
  record_.tick = sim.tick();
  record_.t_ns = sim.time_ns();
  const LoopTick& tick = loop_.Tick(t);
  record_.step_time_us = 1e-3 * static_cast<double>(tick.step_time_ns);
  record_.clearance_m = tick.line_of_sight_m;
  record_.gaze_line_active = tick.line_of_sight_active;
  record_.object_distance_m = tick.object_distance_m;

  static_cast<LoopMetrics&>(metrics_) = loop_.metrics();
  metrics_.final_error_m = loop_.result().error_m;
  metrics_.step_times_us.push_back(record_.step_time_us);
  metrics_.joint_acceleration.push_back(tick.acceleration_peak);
  metrics_.joint_jerk.push_back(tick.jerk_peak);
  if (tick.pair_switched) metrics_.switch_ticks.push_back(record_.tick);
  return true;
}

SwitchSmoothness SmoothnessAroundSwitches(const ScenarioMetrics& metrics, int window_ticks) {
  SwitchSmoothness s;
  s.switches = static_cast<std::int64_t>(metrics.switch_ticks.size());
  const auto n = static_cast<std::int64_t>(metrics.joint_acceleration.size());
  for (const std::int64_t tick : metrics.switch_ticks) {
    for (std::int64_t i = std::max<std::int64_t>(0, tick - window_ticks); i < std::min(n, tick + window_ticks + 1); ++i) {
      s.peak_acceleration = std::max(s.peak_acceleration, metrics.joint_acceleration[static_cast<size_t>(i)]);
      s.peak_jerk = std::max(s.peak_jerk, metrics.joint_jerk[static_cast<size_t>(i)]);
    }
  }
  return s;
}

std::uint64_t TrialSeed(std::uint64_t campaign_seed, std::int64_t trial) {
  return campaign_seed + static_cast<std::uint64_t>(trial);
}

}  // namespace pointguard::robot_sim
