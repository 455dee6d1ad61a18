#pragma once
// The control half of a run: perception results handed to the controller, the 200 Hz
// controller step and the simulated robot, with the metrics the summary reports.
//
// One ClosedLoop serves lockstep runs (called from the scheduler's events) and the real-time
// control thread (called from the periodic loop): Deliver() and Tick() allocate nothing and
// never throw, so the same code runs in both.
//
// Hand-off: a perception result carries each hand's track (the tracker's filter state) in
// its tracking frame F, and X_WF. On delivery the track is predicted to the delivery time
// (latency compensation) and becomes that hand's goal; at every tick after it, until the next
// delivery, the goal is the track predicted to that tick. A goal that stepped at 10 Hz moved
// the gaze capsules (which end at the goals) in steps too, and a hand resting against one
// rippled at 10 Hz; the prediction moves both smoothly. A lost target follows the run's lost
// policy: hold_last keeps the last goal, return_to_rest sends the hand back to its rest
// posture. A hand never seen keeps the initial posture. With no goal the gaze aims at the
// goals' midpoint (the controller's default), so the head follows the targets.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/app/pipeline/lost_target.h"
#include "pointguard/app/pipeline/target_handoff.h"
#include "pointguard/app/record/log_row.h"
#include "pointguard/app/runtime/binned_quantiles.h"
#include "pointguard/app/runtime/latency_stats.h"
#include "pointguard/control/controller.h"
#include "pointguard/perception/tracker.h"
#include "pointguard/robot_sim/control_loop.h"

namespace pointguard::app {

// What the closed loop measured beyond the control loop's metrics (robot_sim::LoopMetrics:
// ticks, self-collision, gaze clearance, invalid steps, joint limits).
// Invariant: the error sums cover error_ticks ticks each.
struct ClosedLoopMetrics {
  std::int64_t handoffs = 0;
  std::int64_t occlusion_state_changes = 0; // gaze capsules switching on or off
  std::int64_t lost_ticks = 0;      // ticks during which some hand's target was lost
  std::array<double, control::kNumHands> error_sum_m{};  // sum over ticks with a goal of |hand - goal|
  std::array<std::int64_t, control::kNumHands> error_ticks{};
  std::array<double, control::kNumHands> true_error_sum_m{};  // |hand - true target|, when known
  std::array<std::int64_t, control::kNumHands> true_error_ticks{};
  LatencyStats step_time;           // wall time of Controller::Step [ns] (never in the log)
  // [urad] each hand's pointing error (control/pointing.h) over the ticks it has a goal:
  // against the target it was given, and against the true target when the run knows it.
  std::array<BinnedQuantiles, control::kNumHands> pointing_urad{PointingStats(), PointingStats()};
  std::array<BinnedQuantiles, control::kNumHands> true_pointing_urad{PointingStats(), PointingStats()};

  static constexpr double kUradPerRad = 1e6;  // the unit of the pointing histograms
  // 0.1 mrad (0.006 degree) bins over [0, pi].
  static BinnedQuantiles PointingStats() { return BinnedQuantiles(100, 3'141'593); }
};

class ClosedLoop {
 public:
  // Starts at `q0`; `walk` makes the heel walk (paper exp. 4). Throws on a bad config.
  ClosedLoop(const control::RobotModel& model, const control::ControllerConfig& config,
             const perception::TrackerSettings& tracking, LostTargetPolicy lost_policy, const Eigen::VectorXd& q0,
             bool gaze_capsules, const std::optional<robot_sim::WalkCommand>& walk);

  // Hands one perception result to the controller at now_ns. Never throws or allocates.
  void Deliver(const TargetHandoff& handoff, std::int64_t now_ns);
  // One control period at t_ns (t_ns - start is the walking clock): walking, Step, integrate.
  void Tick(std::int64_t tick, std::int64_t t_ns, std::int64_t start_ns);
  // The true targets in W at this tick, when the run knows them (sim, datasets with truth):
  // recorded in the log and in the hand-target error against the truth.
  void SetTruth(const std::array<std::optional<Eigen::Vector3d>, control::kNumHands>& p_W_true);

  // The log.csv columns, and one row of the last tick.
  std::vector<std::string> LogColumns(bool with_truth) const;
  void FillRow(LogRow& row, bool with_truth) const;

  const control::Controller& controller() const { return loop_.controller(); }
  control::Controller& controller() { return loop_.controller(); }
  const robot_sim::KinematicSim& sim() const { return loop_.sim(); }
  const Eigen::VectorXd& q_stepped() const { return loop_.q_stepped(); }  // q of the last Step
  // Self-collision (the model's pairs only: an arm inside a gaze capsule is in the cameras'
  // view, not in collision, and is measured apart as the virtual distance).
  const robot_sim::LoopMetrics& loop_metrics() const { return loop_.metrics(); }
  const ClosedLoopMetrics& metrics() const { return metrics_; }
  const std::array<std::optional<Eigen::Vector3d>, control::kNumHands>& truth() const { return p_W_true_; }
  std::int64_t tick() const { return tick_; }
  std::int64_t t_ns() const { return t_ns_; }
  // The track state of each hand at the last delivery (kLost before the first).
  const std::array<perception::TrackState, control::kNumHands>& track_state() const { return track_state_; }

 private:
  void UpdateStaleness(std::int64_t t_ns);
  void ApplyLostPolicy(std::size_t hand);

  const control::RobotModel& model_;
  robot_sim::ControlLoop loop_;
  perception::TrackerSettings tracking_;
  LostTargetResponse lost_response_;
  std::array<perception::TrackState, control::kNumHands> track_state_{};
  std::array<std::optional<Eigen::Vector3d>, control::kNumHands> p_W_true_{};
  std::array<bool, control::kNumHands> gaze_on_{};
  std::array<std::optional<double>, control::kNumHands> pointing_rad_{}, true_pointing_rad_{};  // this tick's
  TargetHandoff last_;  // the latest hand-off, aged at every tick
  bool has_last_ = false;
  std::int64_t tick_ = -1;
  std::int64_t t_ns_ = 0;
  ClosedLoopMetrics metrics_;
};

}  // namespace pointguard::app
