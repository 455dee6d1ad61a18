#pragma once
// The reaching benchmark: goal pairs the robot can reach by construction, each commanded once
// from the rest posture, and whether the controller gets there.
//
// A goal pair is both hand tips at a random arm posture (the joints between the upper body and
// each tip, uniform within their limits; body and head at rest) whose checked pairs are all
// clear of the orange zone. Two sets are drawn apart:
//   free       every checked pair >= d_a at the goal posture;
//   near-body  the closest pair of a forearm or hand lies in (d_b, d_a).
// A trial succeeds when both tips are within `tolerance_m` of their goals by `deadline_s` and
// stay there for `hold_s`, with no penetration. No file I/O and no wall-clock time here:
// the same model, config and seed give the same trial bit for bit.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pointguard/control/controller.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::robot_sim {

enum class GoalSet { kFree, kNearBody };
const char* GoalSetName(GoalSet set);  // "free", "near-body"

struct ReachGoal {
  std::uint64_t seed = 0;
  GoalSet set = GoalSet::kFree;
  std::array<Eigen::Vector3d, control::kNumHands> p_W{};  // m, tip goals, right then left
  double clearance_m = 0.0;  // m, the closest checked pair at the goal posture
  double limb_clearance_m = 0.0;  // m, the closest pair of a forearm or hand there
  Eigen::VectorXd q;         // the goal posture
};

struct ReachCriteria {
  double tolerance_m = 0.01;   // m, both tips this close to their goals
  double deadline_s = 5.0;     // s, reached by then
  double hold_s = 0.5;         // s, and still there for this long
  double stall_speed = 0.002;  // m/s, a tip slower than this over the last hold_s has stopped
  double limit_margin = 0.05;  // a joint within this fraction of its range of a limit is at it
                               // (the controller slows joints well before their limits)
};

// Why a trial ended as it did. A trial that did not reach is classified at its end: still
// moving (timeout); stopped with a pair in the yellow zone holding it (a local minimum of the
// reactive controller); stopped with a controlled joint at a limit and no pair near (joint
// limit); stopped otherwise, e.g. at a singularity (a local minimum too).
enum class ReachOutcome { kReached, kPenetration, kJointLimit, kLocalMinimum, kTimeout };
const char* ReachOutcomeName(ReachOutcome outcome);  // "reached", "penetration", ...

// What a trial's end says about it, and the outcome it implies: a penetration fails it
// whatever else happened; otherwise it reached, or it is classified as above.
struct ReachEvidence {
  std::int64_t penetrations = 0;
  bool reached = false;
  double tip_speed_mps = 0.0;  // m/s, the faster tip's mean speed over the last hold_s
  bool pair_in_yellow_zone = false;  // the closest pair at the end is within d_a
  bool joint_at_limit = false;  // a controlled joint (not the heel) at one of its limits
};
ReachOutcome ClassifyReach(const ReachEvidence& evidence, const ReachCriteria& criteria);

struct ReachTrial {
  ReachGoal goal;
  ReachOutcome outcome = ReachOutcome::kTimeout;
  double time_to_reach_s = 0.0;  // s, when both tips came within tolerance for good (reached only)
  std::array<double, control::kNumHands> final_error_m{};  // m, |tip - goal| at the end
  std::string closest_a, closest_b;  // the closest pair at the end
  double closest_distance_m = 0.0;
  std::string limit_joint;           // the joint at its limit (joint limit only)
  std::int64_t ticks = 0;
  std::int64_t penetrations = 0;     // ticks with d < 0
  std::int64_t nan_count = 0;
  std::int64_t joint_limit_violations = 0;
  double min_distance_m = 0.0;
  double peak_joint_acceleration = 0.0;  // rad/s^2
  double peak_joint_jerk = 0.0;          // rad/s^3

  bool reached() const { return outcome == ReachOutcome::kReached; }
  double max_final_error_m() const { return std::max(final_error_m[0], final_error_m[1]); }
};

// What the benchmark samples and classifies, derived from the model once.
class ReachSetup {
 public:
  // Throws std::runtime_error when the model has no hand tip point or no arm joint.
  ReachSetup(const control::RobotModel& model, const control::ControllerConfig& config);

  const control::RobotModel& model() const { return model_; }
  const control::ControllerConfig& config() const { return config_; }
  // The joints between the upper body and either tip (ascending): what a goal posture varies.
  std::span<const int> arm_joints() const { return arm_joints_; }
  // The forearm and hand segments: those moved by a distal avoidance joint (the elbow).
  std::span<const int> limb_segments() const { return limb_segments_; }
  std::span<const control::SegmentPair> limb_pairs() const { return limb_pairs_; }

  // The goal of one trial: postures drawn from Rng(seed) until one falls in `set`. Throws
  // std::runtime_error when `max_draws` postures gave none (the model cannot make such goals).
  ReachGoal SampleGoal(GoalSet set, std::uint64_t seed, int max_draws = 100000) const;

  // One trial: rest posture, both goals commanded at t = 0, deadline_s + hold_s simulated.
  ReachTrial Run(const ReachGoal& goal, const ReachCriteria& criteria = {}) const;

 private:
  const control::RobotModel& model_;
  control::ControllerConfig config_;
  std::array<int, control::kNumHands> tip_point_{};
  std::vector<int> arm_joints_;
  std::vector<int> controlled_joints_;  // every joint but the heel's
  std::vector<int> limb_segments_;
  std::vector<control::SegmentPair> limb_pairs_;
};

// Trial seeds of one set: seed + k for its k-th goal, so `--goals 1 --seed <it> --set <set>`
// reruns any trial alone.
std::uint64_t ReachTrialSeed(std::uint64_t seed, std::int64_t k);

// Aggregates of one set of trials.
struct ReachStats {
  std::int64_t goals = 0;
  std::int64_t reached = 0;
  double success_rate() const { return goals > 0 ? static_cast<double>(reached) / static_cast<double>(goals) : 0.0; }
};
ReachStats CountReached(std::span<const ReachTrial> trials);
ReachStats CountReached(std::span<const ReachTrial> trials, GoalSet set);

// The p-quantile (0..1) of `values` by linear interpolation; 0 for an empty list.
double Quantile(std::vector<double> values, double p);

}  // namespace pointguard::robot_sim
