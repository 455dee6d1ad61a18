#include "pointguard/robot_sim/scenario.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

namespace pointguard::robot_sim {
namespace {

using control::Hand;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

double MinDistance(std::span<const control::Primitive> a, std::span<const control::Primitive> b) {
  double best = kInf;
  for (const control::Primitive& pa : a) {
    for (const control::Primitive& pb : b) best = std::min(best, control::PrimitiveDistance(pa, pb).distance);
  }
  return best;
}

}  // namespace

ScenarioRun::ScenarioRun(const control::RobotModel& model, const ScenarioSpec& spec,
                         const control::ControllerConfig& config)
    : model_(model),
      spec_(spec),
      controller_(model,
                  [&] {
                    control::ControllerConfig c = config;
                    for (const auto& [name, value] : spec.gains) {
                      if (!c.Set(name, value)) throw std::runtime_error("scenario '" + spec.name + "': gains." + name + ": unknown gain");
                    }
                    try {
                      c.Validate();
                    } catch (const std::invalid_argument& e) {
                      throw std::runtime_error("scenario '" + spec.name + "': " +
                                               (spec.gains.empty() ? "" : "with its gains: ") + e.what());
                    }
                    return c;
                  }()),
      sim_(model, controller_.config().dt) {  // the scenario's gains may set dt too
  if (!(spec.duration > 0.0) || !std::isfinite(spec.duration)) {
    throw std::runtime_error("scenario '" + spec.name + "': duration must be positive");
  }
  Eigen::VectorXd q0 = model.rest_configuration();
  for (const auto& [name, value] : spec.initial) {
    const int j = model.FindJoint(name);
    if (j < 0) throw std::runtime_error("scenario '" + spec.name + "': initial." + name + ": no such joint");
    q0[j] = value;
  }
  if (spec.walk) {
    walking_.emplace(model, *spec.walk, q0[model.JointIndex("heel_x")], q0[model.JointIndex("heel_y")],
                     q0[model.JointIndex("heel_yaw")]);
  }
  sim_.Reset(q0);
  std::stable_sort(spec_.events.begin(), spec_.events.end(),
                   [](const TargetEvent& a, const TargetEvent& b) { return a.t < b.t; });
  controller_.SetGazeCapsulesEnabled(spec.gaze_capsules);
  if (spec.object && !controller_.AttachObject(spec.object->hand, spec.object->capsule_L)) {
    throw std::runtime_error("scenario '" + spec.name + "': object: the capsule must be finite with a positive radius");
  }
  total_ticks_ = static_cast<std::int64_t>(std::llround(spec.duration / config.dt));
  q_stepped_ = sim_.q();
  qdot_prev_ = acc_prev_ = Eigen::VectorXd::Zero(model.num_joints());
  // The arm segments (moved by an avoidance joint), for the line-of-sight clearance.
  const control::CollisionWorld& world = controller_.world();
  for (int s = 0; s < static_cast<int>(model.segments().size()); ++s) {
    for (const int j : model.avoidance_joints()) {
      if (model.Moves(j, world.segment_link(s))) {
        arm_segments_.push_back(s);
        break;
      }
    }
  }
  if (spec.object) {
    const int object = controller_.object_segment(spec.object->hand);
    for (const control::SegmentPair& pair : world.pairs()) {
      if (pair.a == object || pair.b == object) object_pairs_.push_back(pair);
    }
  }
  metrics_.min_distance_m = kInf;
  metrics_.min_gaze_clearance_m = kInf;
  metrics_.min_object_distance_m = kInf;
  metrics_.step_times_us.reserve(static_cast<size_t>(total_ticks_));
  metrics_.joint_acceleration.reserve(static_cast<size_t>(total_ticks_));
  metrics_.joint_jerk.reserve(static_cast<size_t>(total_ticks_));
}

bool ScenarioRun::Tick() {
  if (sim_.tick() >= total_ticks_) return false;
  const double t = time();
  while (next_event_ < spec_.events.size() && spec_.events[next_event_].t <= t + 1e-9) {
    const TargetEvent& e = spec_.events[next_event_++];
    if (e.gaze) {
      controller_.SetGazePoint(e.p_W);
    } else {
      controller_.SetTarget(e.hand, e.p_W);
    }
  }
  q_stepped_ = sim_.q();
  if (walking_) {
    walking_->Apply(walking_->Evaluate(t), q_stepped_, controller_.world());
    for (const int j : walking_->heel_joints()) sim_.SetJoint(j, q_stepped_[j]);
    q_stepped_ = sim_.q();
  }
  const auto start = std::chrono::steady_clock::now();
  const control::StepResult& r = controller_.Step(q_stepped_);
  const auto stop = std::chrono::steady_clock::now();

  record_.tick = sim_.tick();
  record_.t_ns = sim_.time_ns();
  record_.step_time_us = std::chrono::duration<double, std::micro>(stop - start).count();
  metrics_.step_times_us.push_back(record_.step_time_us);

  // Safety metrics.
  ++metrics_.ticks;
  if (r.num_evaluated > 0) {
    metrics_.min_distance_m = std::min(metrics_.min_distance_m, r.d);
    if (r.d < 0.0) ++metrics_.penetrations;
    const double d_safe = controller_.config().d_safe;
    const int a = r.closest.segment_a, b = r.closest.segment_b;
    if (r.d < d_safe && prev_a_ >= 0 && (a != prev_a_ || b != prev_b_)) {
      ++metrics_.pair_switches;
      metrics_.switch_ticks.push_back(sim_.tick());
    }
    prev_a_ = r.d < d_safe ? a : -1;
    prev_b_ = r.d < d_safe ? b : -1;
  }
  if (r.status != control::StepStatus::kOk) ++metrics_.invalid_steps;
  if (!r.qdot.allFinite()) ++metrics_.nan_count;
  const double dt = sim_.dt();
  const Eigen::VectorXd acc = (r.qdot - qdot_prev_) / dt;
  const Eigen::VectorXd jerk = (acc - acc_prev_) / dt;
  const double acc_peak = sim_.tick() >= 1 ? acc.cwiseAbs().maxCoeff() : 0.0;
  const double jerk_peak = sim_.tick() >= 2 ? jerk.cwiseAbs().maxCoeff() : 0.0;
  metrics_.peak_joint_acceleration = std::max(metrics_.peak_joint_acceleration, acc_peak);
  metrics_.peak_joint_jerk = std::max(metrics_.peak_joint_jerk, jerk_peak);
  metrics_.joint_acceleration.push_back(acc_peak);
  metrics_.joint_jerk.push_back(jerk_peak);
  qdot_prev_ = r.qdot;
  acc_prev_ = acc;
  for (size_t h = 0; h < 2; ++h) metrics_.final_error_m[h] = r.error_m[h];

  // The lines of sight to the goals, whether or not the controller avoids them.
  const control::CollisionWorld& world = controller_.world();
  const control::ControllerConfig& config = controller_.config();
  const Vector3d p_WC = controller_.kinematics().PointInWorld(model_.points()[static_cast<size_t>(model_.PointIndex(config.camera))]);
  record_.clearance_m = kInf;
  record_.gaze_line_active = false;
  for (const Hand hand : control::kHands) {
    const size_t h = static_cast<size_t>(hand);
    if (!controller_.has_target(hand) || r.error_m[h] <= config.grasp_radius) continue;
    const Vector3d line = controller_.target(hand) - p_WC;
    if (line.norm() <= config.gaze_margin + 1e-3) continue;
    const Vector3d end = controller_.target(hand) - line * (config.gaze_margin / line.norm());
    const control::Primitive gaze = control::Primitive::MakeCapsule({p_WC, end, config.gaze_radius});
    record_.gaze_line_active = true;
    for (const int s : arm_segments_) record_.clearance_m = std::min(record_.clearance_m, MinDistance(world.WorldPrimitives(s), {&gaze, 1}));
  }
  if (record_.gaze_line_active) metrics_.min_gaze_clearance_m = std::min(metrics_.min_gaze_clearance_m, record_.clearance_m);
  record_.object_distance_m = kInf;
  for (const control::SegmentPair& pair : object_pairs_) {
    record_.object_distance_m = std::min(record_.object_distance_m, world.Distance(pair.a, pair.b).distance);
  }
  metrics_.min_object_distance_m = std::min(metrics_.min_object_distance_m, record_.object_distance_m);

  sim_.Integrate(r.qdot);
  if (!sim_.q().allFinite()) ++metrics_.nan_count;
  metrics_.position_clamps = sim_.counters().position_clamps;
  metrics_.velocity_clamps = sim_.counters().velocity_clamps;
  metrics_.joint_limit_violations = metrics_.position_clamps + metrics_.velocity_clamps;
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
