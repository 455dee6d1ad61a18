#include "pointguard/control/goal_posture.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pointguard::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool Contains(std::span<const int> list, int value) { return std::find(list.begin(), list.end(), value) != list.end(); }

}  // namespace

std::vector<int> ArmJoints(const RobotModel& model, Hand hand) {
  std::vector<int> joints;
  const size_t h = HandIndex(hand);
  if (model.end_effectors().size() <= h) return joints;
  const std::span<const int> body = model.support(model.upper_body_link());
  const int tip = model.end_effectors()[h].tip_point;
  for (const int j : model.support(model.points()[static_cast<size_t>(tip)].link)) {
    if (!Contains(body, j)) joints.push_back(j);
  }
  std::sort(joints.begin(), joints.end());
  return joints;
}

GoalPostureSearch::GoalPostureSearch(const RobotModel& model, const GoalPostureOptions& options, std::uint64_t seed)
    : model_(model),
      options_(options),
      rng_(seed),
      seed_(seed),
      ws_(model),
      world_(model, 0, 0, 0),
      report_(static_cast<int>(model.collision_pairs().size()) + 1) {
  options_.starts = std::clamp(options_.starts, 1, kMaxStarts);
  J_.resize(3, model.num_joints());
  J_y_.resize(model.num_joints());
  q_work_ = q_candidate_ = JointVector::Zero(model.num_joints());
  if (model.end_effectors().size() < kNumHands) return;  // nothing to search (the controller refuses such a model)
  for (const Hand hand : kHands) {
    tip_point_[HandIndex(hand)] = model.end_effectors()[HandIndex(hand)].tip_point;
    arm_joints_[HandIndex(hand)] = ArmJoints(model, hand);
  }
}

Eigen::Vector3d GoalPostureSearch::SolveTip(const std::vector<int>& joints, const Eigen::Vector3d& rhs) const {
  Eigen::Matrix3d JJt = options_.damping * options_.damping * Eigen::Matrix3d::Identity();
  for (const int j : joints) JJt.noalias() += J_.col(j) * J_.col(j).transpose();
  return JJt.ldlt().solve(rhs);
}

bool GoalPostureSearch::SolveArm(size_t h, const Eigen::Vector3d& p_W_goal) {
  const BodyPoint& tip = model_.points()[static_cast<size_t>(tip_point_[h])];
  const std::vector<int>& joints = arm_joints_[h];
  for (int it = 0; it <= options_.iterations; ++it) {
    ForwardKinematics(model_, q_work_, ws_);
    ++evaluations_;
    const Eigen::Vector3d p = ws_.PointInWorld(tip);
    const Eigen::Vector3d e = p_W_goal - p;
    if (e.norm() <= options_.tolerance_m) return true;
    if (it == options_.iterations) break;
    PointJacobian(model_, ws_, tip.link, p, J_);
    // dq = J^T (J J^T + lambda^2 I)^-1 e over the arm joints.
    const Eigen::Vector3d y = SolveTip(joints, e);
    for (const int j : joints) {
      const Joint& joint = model_.joint(j);
      const double margin = options_.limit_margin * (joint.upper - joint.lower);
      q_work_[j] = std::clamp(q_work_[j] + J_.col(j).dot(y), joint.lower + margin, joint.upper - margin);
    }
  }
  return false;
}

double GoalPostureSearch::Clearance(const JointVector& q) {
  ForwardKinematics(model_, q, ws_);
  world_.UpdatePoses(ws_);
  world_.Evaluate(0.0, report_);
  ++evaluations_;
  return report_.num_evaluated == 0 ? kInf : report_.closest.distance;
}

bool GoalPostureSearch::PathClear(const JointVector& q_from, const JointVector& q_to, double at_start) {
  // The goal posture keeps clearance_m; the way there keeps path_clearance_m, or as much as
  // its ends have when that is less (a goal near the body is approached to it, and a hand
  // resting on the body leaves from there).
  const double at_goal = Clearance(q_to);
  if (!(at_goal > options_.clearance_m)) return false;
  const double on_path = std::min({options_.path_clearance_m, at_goal, at_start});
  for (int k = options_.path_checks - 1; k >= 1; --k) {
    const double s = static_cast<double>(k) / static_cast<double>(options_.path_checks);
    q_candidate_ = q_from + s * (q_to - q_from);
    if (!(Clearance(q_candidate_) >= on_path)) return false;
  }
  return true;
}

bool GoalPostureSearch::DirectWayReaches(const JointVector& q, const std::array<Eigen::Vector3d, kNumHands>& p_W_goal,
                                         const std::array<bool, kNumHands>& hands) {
  evaluations_ = 0;
  if (tip_point_[0] < 0 || tip_point_[1] < 0) return false;
  bool near_pair = false;  // the closest pair is within path_clearance_m, and J_y_ is its row
  double near_distance = 0.0;
  q_work_ = q;
  for (int step = 0; step < options_.rollout_steps; ++step) {
    ForwardKinematics(model_, q_work_, ws_);
    bool arrived = true;
    for (size_t h = 0; h < kNumHands; ++h) {
      if (!hands[h]) continue;
      const BodyPoint& tip = model_.points()[static_cast<size_t>(tip_point_[h])];
      const Eigen::Vector3d p = ws_.PointInWorld(tip);
      Eigen::Vector3d e = p_W_goal[h] - p;
      const double error = e.norm();
      if (error <= options_.rollout_arrival_m) continue;
      arrived = false;
      if (error > options_.rollout_step_m) e *= options_.rollout_step_m / error;
      PointJacobian(model_, ws_, tip.link, p, J_);
      const Eigen::Vector3d y = SolveTip(arm_joints_[h], e);
      // The damper: J_y dq >= -rollout_damper (d - clearance_m), by moving dq along J_y.
      double closing = 0.0, g2 = 0.0;
      if (near_pair) {
        for (const int j : arm_joints_[h]) {
          closing += J_y_[j] * J_.col(j).dot(y);
          g2 += J_y_[j] * J_y_[j];
        }
      }
      const double allowed = -options_.rollout_damper * (near_distance - options_.clearance_m);
      const double slide = near_pair && g2 > 1e-12 && closing < allowed ? (allowed - closing) / g2 : 0.0;
      for (const int j : arm_joints_[h]) {
        const Joint& joint = model_.joint(j);
        q_work_[j] = std::clamp(q_work_[j] + J_.col(j).dot(y) + slide * J_y_[j], joint.lower, joint.upper);
      }
    }
    near_pair = false;
    ForwardKinematics(model_, q_work_, ws_);
    world_.UpdatePoses(ws_);
    world_.Evaluate(0.0, report_);
    ++evaluations_;
    if (report_.num_evaluated == 0) return arrived;
    const SegmentDistance& pair = report_.closest;
    if (!(pair.distance > 0.0)) return false;
    if (arrived) return true;
    if (pair.distance >= options_.path_clearance_m) continue;
    RelativeNormalJacobian(model_, ws_, pair.link_a, pair.p_WA, pair.link_b, pair.p_WB, pair.nhat_BA_W,
                           model_.all_joints(), J_y_);
    near_pair = true;
    near_distance = pair.distance;
    // The push apart, z = rollout_push (path_clearance_m - d) J_y^T / |J_y|^2 over each arm,
    // less its part that moves the tip: dq = z - J^T (J J^T + lambda^2 I)^-1 J z.
    for (size_t h = 0; h < kNumHands; ++h) {
      if (!hands[h]) continue;
      double g2 = 0.0;
      for (const int j : arm_joints_[h]) g2 += J_y_[j] * J_y_[j];
      if (g2 < 1e-12) continue;
      const BodyPoint& tip = model_.points()[static_cast<size_t>(tip_point_[h])];
      PointJacobian(model_, ws_, tip.link, ws_.PointInWorld(tip), J_);
      const double scale = options_.rollout_push * (options_.path_clearance_m - pair.distance) / g2;
      Eigen::Vector3d Jz = Eigen::Vector3d::Zero();
      for (const int j : arm_joints_[h]) Jz.noalias() += J_.col(j) * (scale * J_y_[j]);
      const Eigen::Vector3d y = SolveTip(arm_joints_[h], Jz);
      for (const int j : arm_joints_[h]) {
        const Joint& joint = model_.joint(j);
        q_work_[j] = std::clamp(q_work_[j] + scale * J_y_[j] - J_.col(j).dot(y), joint.lower, joint.upper);
      }
    }
  }
  return false;
}

bool GoalPostureSearch::Search(const JointVector& q, const std::array<Eigen::Vector3d, kNumHands>& p_W_goal,
                               const std::array<bool, kNumHands>& search, JointVector& q_goal) {
  evaluations_ = 0;
  q_goal = q;
  if (tip_point_[0] < 0 || tip_point_[1] < 0) return false;
  rng_.seed(seed_);  // the same inputs give the same posture
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (size_t h = 0; h < kNumHands; ++h) {
    num_solutions_[h] = 0;
    const std::vector<int>& joints = arm_joints_[h];
    const int starts = search[h] ? options_.starts : 1;
    for (int k = 0; k < starts; ++k) {
      q_work_ = q;
      if (k > 0) {
        for (const int j : joints) {
          const Joint& joint = model_.joint(j);
          q_work_[j] = joint.lower + (joint.upper - joint.lower) * unit(rng_);
        }
      }
      if (search[h] && !SolveArm(h, p_W_goal[h])) continue;
      const int n = num_solutions_[h]++;
      JointVector& solution = solutions_[h][static_cast<size_t>(n)];
      solution.resize(static_cast<Eigen::Index>(joints.size()));
      double cost = 0.0;  // rad, the largest joint move: the path's length in time
      for (size_t i = 0; i < joints.size(); ++i) {
        solution[static_cast<Eigen::Index>(i)] = q_work_[joints[i]];
        cost = std::max(cost, std::abs(q_work_[joints[i]] - q[joints[i]]));
      }
      cost_[h][static_cast<size_t>(n)] = cost;
    }
    if (num_solutions_[h] == 0) {
      q_goal = q;
      return false;
    }
  }
  const double at_start = Clearance(q);
  // Pairs of arm solutions, cheapest first, until one's path is clear.
  std::array<int, kMaxStarts * kMaxStarts> order{};
  int num_pairs = 0;
  for (int a = 0; a < num_solutions_[0]; ++a) {
    for (int b = 0; b < num_solutions_[1]; ++b) order[static_cast<size_t>(num_pairs++)] = a * kMaxStarts + b;
  }
  const auto pair_cost = [&](int ab) {
    return std::max(cost_[0][static_cast<size_t>(ab / kMaxStarts)], cost_[1][static_cast<size_t>(ab % kMaxStarts)]);
  };
  std::sort(order.begin(), order.begin() + num_pairs, [&](int x, int y) { return pair_cost(x) < pair_cost(y); });
  for (int i = 0; i < num_pairs; ++i) {
    const std::array<int, kNumHands> pick = {order[static_cast<size_t>(i)] / kMaxStarts, order[static_cast<size_t>(i)] % kMaxStarts};
    q_goal = q;
    for (size_t h = 0; h < kNumHands; ++h) {
      const JointVector& solution = solutions_[h][static_cast<size_t>(pick[h])];
      for (size_t k = 0; k < arm_joints_[h].size(); ++k) q_goal[arm_joints_[h][k]] = solution[static_cast<Eigen::Index>(k)];
    }
    if (PathClear(q, q_goal, at_start)) return true;
  }
  q_goal = q;
  return false;
}

}  // namespace pointguard::control
