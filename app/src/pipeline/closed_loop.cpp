#include "pointguard/app/pipeline/closed_loop.h"

#include <cmath>
#include <numbers>
#include <string>


namespace pointguard::app {
namespace {

using control::Hand;
using control::kNumHands;

const char* ShortState(perception::TrackState state) {
  switch (state) {
    case perception::TrackState::kTracking: return "tracking";
    case perception::TrackState::kCoasting: return "coasting";
    case perception::TrackState::kLost: return "lost";
  }
  return "lost";
}

}  // namespace

ClosedLoop::ClosedLoop(const control::RobotModel& model, const control::ControllerConfig& config,
                       const perception::TrackerSettings& tracking, LostTargetPolicy lost_policy, const Eigen::VectorXd& q0,
                       bool gaze_capsules, const std::optional<robot_sim::WalkCommand>& walk)
    : model_(model),
      loop_(model, config, q0, {.walk = walk, .measures = {.self_distance = true, .virtual_distance = true}}),
      tracking_(tracking),
      lost_response_(model, config, lost_policy) {
  loop_.controller().SetGazeCapsulesEnabled(gaze_capsules);
  track_state_.fill(perception::TrackState::kLost);
}

void ClosedLoop::Deliver(const TargetHandoff& handoff, std::int64_t now_ns) {
  ++metrics_.handoffs;
  last_ = handoff;
  has_last_ = true;
  for (std::size_t h = 0; h < kNumHands; ++h) {
    if (!handoff.has_track[h]) continue;
    const perception::TrackedTarget target = perception::PredictTrack(handoff.tracks[h], tracking_, now_ns);
    track_state_[h] = target.state;
    if (target.state != perception::TrackState::kLost) {
      loop_.controller().SetTarget(control::kHands[h], handoff.X_WF * target.p_BT);
    } else {
      ApplyLostPolicy(h);
    }
  }
}

void ClosedLoop::UpdateStaleness(std::int64_t t_ns) {
  // Between hand-offs (and through a perception stall) a target ages at every tick: the goal
  // follows its prediction, and once it is older than lost_after_s it is lost, exactly as if
  // perception had reported it lost.
  if (!has_last_) return;
  for (std::size_t h = 0; h < kNumHands; ++h) {
    if (!last_.has_track[h]) continue;
    const perception::TrackedTarget target = perception::PredictTrack(last_.tracks[h], tracking_, t_ns);
    if (target.state == perception::TrackState::kLost && track_state_[h] != perception::TrackState::kLost) ApplyLostPolicy(h);
    if (target.state != perception::TrackState::kLost) loop_.controller().SetTarget(control::kHands[h], last_.X_WF * target.p_BT);
    track_state_[h] = target.state;
  }
}

void ClosedLoop::ApplyLostPolicy(std::size_t h) {
  // A target never seen leaves the initial posture whatever the policy.
  if (!last_.tracks[h].initialized) return;
  if (const Eigen::Vector3d* p_W_goal = lost_response_.GoalWhenLost(control::kHands[h])) {
    loop_.controller().SetTarget(control::kHands[h], *p_W_goal);
  }
}

void ClosedLoop::SetTruth(const std::array<std::optional<Eigen::Vector3d>, kNumHands>& p_W_true) {
  p_W_true_ = p_W_true;
}

void ClosedLoop::Tick(std::int64_t tick, std::int64_t t_ns, std::int64_t start_ns) {
  tick_ = tick;
  t_ns_ = t_ns;
  UpdateStaleness(t_ns);
  const robot_sim::LoopTick& done = loop_.Tick(static_cast<double>(t_ns - start_ns) * 1e-9);
  metrics_.step_time.Add(done.step_time_ns);
  const control::StepResult& r = loop_.result();
  const control::Controller& controller = loop_.controller();
  bool lost = false;
  for (std::size_t h = 0; h < kNumHands; ++h) {
    if (r.gaze_capsule_on[h] != gaze_on_[h] && loop_.metrics().ticks > 1) ++metrics_.occlusion_state_changes;
    gaze_on_[h] = r.gaze_capsule_on[h];
    const bool has_goal = controller.has_target(control::kHands[h]);
    lost = lost || (has_goal && track_state_[h] == perception::TrackState::kLost);
    pointing_rad_[h].reset();
    true_pointing_rad_[h].reset();
    if (has_goal) {
      metrics_.error_sum_m[h] += r.error_m[h];
      ++metrics_.error_ticks[h];
      pointing_rad_[h] = control::PointingErrorRad(r.p_W_shoulder[h], r.p_W_hand[h], controller.target(control::kHands[h]));
      metrics_.pointing_urad[h].Add(std::llround(*pointing_rad_[h] * ClosedLoopMetrics::kUradPerRad));
    }
    if (p_W_true_[h]) {
      metrics_.true_error_sum_m[h] += (r.p_W_hand[h] - *p_W_true_[h]).norm();
      ++metrics_.true_error_ticks[h];
      if (has_goal) {
        true_pointing_rad_[h] = control::PointingErrorRad(r.p_W_shoulder[h], r.p_W_hand[h], *p_W_true_[h]);
        metrics_.true_pointing_urad[h].Add(std::llround(*true_pointing_rad_[h] * ClosedLoopMetrics::kUradPerRad));
      }
    }
  }
  if (lost) ++metrics_.lost_ticks;
}

std::vector<std::string> ClosedLoop::LogColumns(bool with_truth) const {
  std::vector<std::string> columns = {"t_ns", "tick", "d_m", "force_mps", "f_d", "zone", "closest_a", "closest_b",
                                      "err_right_m", "err_left_m"};
  std::vector<const char*> points = {"hand", "target", "reference"};
  if (with_truth) points.push_back("true");
  for (const char* what : points) {
    for (const char* hand : {"right", "left"}) {
      for (const char* axis : {"x", "y", "z"}) columns.push_back(std::string(what) + "_" + hand + "_" + axis);
    }
  }
  for (const char* c : {"track_right", "track_left", "yellow_pairs", "avoid_rows", "filter_active",
                        "filter_correction", "gaze_right_on", "gaze_left_on", "gaze_error_rad", "status",
                        "point_right_deg", "point_left_deg"}) {
    columns.emplace_back(c);
  }
  if (with_truth) {
    columns.emplace_back("point_true_right_deg");
    columns.emplace_back("point_true_left_deg");
  }
  for (const control::Joint& joint : model_.joints()) columns.push_back("q_" + joint.name);
  for (const control::Joint& joint : model_.joints()) columns.push_back("qdot_" + joint.name);
  return columns;
}

void ClosedLoop::FillRow(LogRow& row, bool with_truth) const {
  const control::StepResult& r = loop_.result();
  const control::Controller& controller = loop_.controller();
  std::size_t c = 0;
  row.Set(c++, t_ns_);
  row.Set(c++, tick_);
  if (std::isfinite(r.d)) row.Set(c, r.d);  // nothing evaluated: an empty cell
  ++c;
  row.Set(c++, r.force);
  row.Set(c++, r.f);
  row.Set(c++, control::ZoneName(r.zone));
  row.Set(c++, r.closest_a);
  row.Set(c++, r.closest_b);
  for (std::size_t h = 0; h < kNumHands; ++h) {
    if (controller.has_target(control::kHands[h])) row.Set(c, r.error_m[h]);
    ++c;
  }
  for (const auto* points : {&r.p_W_hand, &r.p_W_target, &r.p_W_reference}) {
    for (std::size_t h = 0; h < kNumHands; ++h) {
      for (int k = 0; k < 3; ++k) row.Set(c++, (*points)[h][k]);
    }
  }
  if (with_truth) {
    for (std::size_t h = 0; h < kNumHands; ++h) {
      for (int k = 0; k < 3; ++k) {
        if (p_W_true_[h]) row.Set(c, (*p_W_true_[h])[k]);
        ++c;
      }
    }
  }
  for (std::size_t h = 0; h < kNumHands; ++h) row.Set(c++, ShortState(track_state_[h]));
  row.Set(c++, static_cast<std::int64_t>(r.yellow_pairs.size()));
  row.Set(c++, r.num_avoid_rows);
  row.Set(c++, r.filter.active ? 1 : 0);
  row.Set(c++, r.filter.correction);
  row.Set(c++, r.gaze_capsule_on[0] ? 1 : 0);
  row.Set(c++, r.gaze_capsule_on[1] ? 1 : 0);
  row.Set(c++, r.gaze_error_rad);
  row.Set(c++, control::StepStatusName(r.status));
  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  const auto angle = [&](const std::optional<double>& rad) {
    if (rad) row.Set(c, kDegPerRad * *rad);  // no goal: an empty cell
    ++c;
  };
  for (const auto& rad : pointing_rad_) angle(rad);
  if (with_truth) {
    for (const auto& rad : true_pointing_rad_) angle(rad);
  }
  const Eigen::VectorXd& q_stepped = loop_.q_stepped();
  for (Eigen::Index j = 0; j < q_stepped.size(); ++j) row.Set(c++, q_stepped[j]);
  for (Eigen::Index j = 0; j < r.qdot.size(); ++j) row.Set(c++, r.qdot[j]);
}

}  // namespace pointguard::app
