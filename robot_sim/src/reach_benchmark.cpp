#include "pointguard/robot_sim/reach_benchmark.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/goal_posture.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/scenario.h"

namespace pointguard::robot_sim {
namespace {

using control::Hand;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Contains(std::span<const int> list, int value) { return std::find(list.begin(), list.end(), value) != list.end(); }

}  // namespace

const char* GoalSetName(GoalSet set) { return set == GoalSet::kFree ? "free" : "near-body"; }

const char* ReachOutcomeName(ReachOutcome outcome) {
  switch (outcome) {
    case ReachOutcome::kReached: return "reached";
    case ReachOutcome::kPenetration: return "penetration";
    case ReachOutcome::kJointLimit: return "joint_limit";
    case ReachOutcome::kLocalMinimum: return "local_minimum";
    case ReachOutcome::kTimeout: return "timeout";
  }
  return "?";
}

ReachOutcome ClassifyReach(const ReachEvidence& evidence, const ReachCriteria& criteria) {
  if (evidence.penetrations > 0) return ReachOutcome::kPenetration;
  if (evidence.reached) return ReachOutcome::kReached;
  if (evidence.tip_speed_mps >= criteria.stall_speed) return ReachOutcome::kTimeout;
  return evidence.joint_at_limit && !evidence.pair_in_yellow_zone ? ReachOutcome::kJointLimit : ReachOutcome::kLocalMinimum;
}

std::uint64_t ReachTrialSeed(std::uint64_t seed, std::int64_t k) { return seed + static_cast<std::uint64_t>(k); }

ReachSetup::ReachSetup(const control::RobotModel& model, const control::ControllerConfig& config)
    : model_(model), config_(config) {
  tip_point_ = {model.PointIndex(config.right_tip), model.PointIndex(config.left_tip)};
  // Arm joints: those that move a tip but not the upper body (the heel, the virtual link and
  // the torso stay at rest, so every goal is reachable by the arms alone).
  for (const Hand hand : control::kHands) {
    for (const int j : control::ArmJoints(model, hand)) {
      if (!Contains(arm_joints_, j)) arm_joints_.push_back(j);
    }
  }
  std::sort(arm_joints_.begin(), arm_joints_.end());
  const std::span<const int> heel = model.support(model.base_link());
  for (int j = 0; j < model.num_joints(); ++j) {
    if (!Contains(heel, j)) controlled_joints_.push_back(j);
  }
  if (arm_joints_.empty()) throw std::runtime_error("model '" + model.name() + "': no joint moves a hand tip");

  // Limb segments: moved by an avoidance joint that no other avoidance joint follows (the
  // elbow of the paper's 3 + 1), i.e. the forearm and the hand.
  std::vector<int> distal;
  for (const int j : model.avoidance_joints()) {
    bool followed = false;
    for (const int k : model.avoidance_joints()) followed = followed || (k != j && model.Moves(j, k));
    if (!followed) distal.push_back(j);
  }
  const std::span<const control::Segment> segments = model.segments();
  for (int s = 0; s < static_cast<int>(segments.size()); ++s) {
    for (const int j : distal) {
      if (model.Moves(j, segments[static_cast<size_t>(s)].link)) {
        limb_segments_.push_back(s);
        break;
      }
    }
  }
  for (const control::SegmentPair& pair : model.collision_pairs()) {
    if (Contains(limb_segments_, pair.a) || Contains(limb_segments_, pair.b)) limb_pairs_.push_back(pair);
  }
}

ReachGoal ReachSetup::SampleGoal(GoalSet set, std::uint64_t seed, int max_draws) const {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  control::KinematicsWorkspace ws(model_);
  control::CollisionWorld world(model_, 0, 0, 0);
  control::CollisionReport all(64), limb(64);
  for (int draw = 0; draw < max_draws; ++draw) {
    Eigen::VectorXd q = model_.rest_configuration();
    for (const int j : arm_joints_) {
      const control::Joint& joint = model_.joint(j);
      q[j] = joint.lower + (joint.upper - joint.lower) * unit(rng);
    }
    control::ForwardKinematics(model_, q, ws);
    world.UpdatePoses(ws);
    world.Evaluate(0.0, all);
    world.Evaluate(limb_pairs_, 0.0, limb);
    const double d = all.num_evaluated > 0 ? all.closest.distance : kInf;
    const double d_limb = limb.num_evaluated > 0 ? limb.closest.distance : kInf;
    if (!(d > config_.d_b)) continue;  // every checked pair clear of the orange zone
    const bool in_set = set == GoalSet::kFree ? d >= config_.d_a : d_limb < config_.d_a;
    if (!in_set) continue;
    ReachGoal goal;
    goal.seed = seed;
    goal.set = set;
    for (size_t h = 0; h < control::kNumHands; ++h) goal.p_W[h] = ws.PointInWorld(model_.points()[static_cast<size_t>(tip_point_[h])]);
    goal.clearance_m = d;
    goal.limb_clearance_m = d_limb;
    goal.q = q;
    return goal;
  }
  throw std::runtime_error("reach: model '" + model_.name() + "': no " + GoalSetName(set) + " goal posture in " +
                           std::to_string(max_draws) + " draws (seed " + std::to_string(seed) + ")");
}

ReachTrial ReachSetup::Run(const ReachGoal& goal, const ReachCriteria& criteria) const {
  ScenarioSpec spec;
  spec.name = std::string("reach_") + GoalSetName(goal.set) + "_" + std::to_string(goal.seed);
  spec.description = "reaching benchmark trial";
  spec.seed = goal.seed;
  spec.duration = criteria.deadline_s + criteria.hold_s;
  for (const Hand hand : control::kHands) spec.events.push_back({0.0, hand, goal.p_W[static_cast<size_t>(hand)], false});
  ScenarioRun run(model_, spec, config_);

  const double dt = run.controller().config().dt;
  const auto hold_ticks = static_cast<std::int64_t>(std::llround(criteria.hold_s / dt));
  // Tip positions of the last hold_ticks + 1 ticks, for the speed at the end.
  std::vector<std::array<Eigen::Vector3d, control::kNumHands>> recent(static_cast<size_t>(hold_ticks + 1));
  std::int64_t tick = 0;
  std::int64_t inside_since = -1;  // first tick of the current run of ticks within tolerance
  std::int64_t reached_at = -1;
  const auto deadline_ticks = static_cast<std::int64_t>(std::llround(criteria.deadline_s / dt));
  while (run.Tick()) {
    const control::StepResult& r = run.result();
    recent[static_cast<size_t>(tick % (hold_ticks + 1))] = r.p_W_hand;
    const bool inside = r.error_m[0] <= criteria.tolerance_m && r.error_m[1] <= criteria.tolerance_m;
    if (!inside) {
      inside_since = -1;
    } else if (inside_since < 0) {
      inside_since = tick;
    }
    if (reached_at < 0 && inside_since >= 0 && inside_since <= deadline_ticks && tick - inside_since >= hold_ticks) {
      reached_at = inside_since;
    }
    ++tick;
  }

  ReachTrial trial;
  trial.goal = goal;
  const ScenarioMetrics& m = run.metrics();
  const control::StepResult& r = run.result();
  trial.ticks = m.ticks;
  trial.penetrations = m.penetrations;
  trial.nan_count = m.nan_count;
  trial.joint_limit_violations = m.joint_limit_violations;
  trial.min_distance_m = m.min_distance_m;
  trial.peak_joint_acceleration = m.peak_joint_acceleration;
  trial.peak_joint_jerk = m.peak_joint_jerk;
  trial.final_error_m = r.error_m;
  trial.closest_a = std::string(r.closest_a);
  trial.closest_b = std::string(r.closest_b);
  trial.closest_distance_m = r.d;
  if (reached_at >= 0) trial.time_to_reach_s = static_cast<double>(reached_at) * dt;

  ReachEvidence evidence;
  evidence.penetrations = m.penetrations;
  evidence.reached = reached_at >= 0;
  evidence.pair_in_yellow_zone = r.num_evaluated > 0 && r.d < config_.d_a;
  if (tick > hold_ticks) {
    const auto& last = recent[static_cast<size_t>((tick - 1) % (hold_ticks + 1))];
    const auto& first = recent[static_cast<size_t>(tick % (hold_ticks + 1))];  // hold_ticks earlier
    for (size_t h = 0; h < control::kNumHands; ++h) {
      evidence.tip_speed_mps = std::max(evidence.tip_speed_mps, (last[h] - first[h]).norm() / criteria.hold_s);
    }
  }
  const Eigen::VectorXd& q = run.sim().q();
  for (const int j : controlled_joints_) {
    const control::Joint& joint = model_.joint(j);
    const double margin = criteria.limit_margin * (joint.upper - joint.lower);
    if (q[j] - joint.lower <= margin || joint.upper - q[j] <= margin) {
      evidence.joint_at_limit = true;
      if (trial.limit_joint.empty()) trial.limit_joint = joint.name;
    }
  }
  trial.outcome = ClassifyReach(evidence, criteria);
  if (trial.outcome != ReachOutcome::kJointLimit) trial.limit_joint.clear();
  return trial;
}

ReachStats CountReached(std::span<const ReachTrial> trials) {
  ReachStats stats;
  for (const ReachTrial& t : trials) {
    ++stats.goals;
    if (t.reached()) ++stats.reached;
  }
  return stats;
}

ReachStats CountReached(std::span<const ReachTrial> trials, GoalSet set) {
  ReachStats stats;
  for (const ReachTrial& t : trials) {
    if (t.goal.set != set) continue;
    ++stats.goals;
    if (t.reached()) ++stats.reached;
  }
  return stats;
}

double Quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (values[hi] - values[lo]) * (pos - static_cast<double>(lo));
}

}  // namespace pointguard::robot_sim
