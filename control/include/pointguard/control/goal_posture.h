#pragma once
// A goal posture for the hands' goals, and whether the straight joint path to it is clear: the
// choice a reactive step cannot make (which way round the body, which arm branch).
//
// The reactive controller moves each hand tip straight towards its goal. Where that line runs
// into the body, or leads the arm into another inverse-kinematics branch than one that reaches
// the goal, it stops short: a local minimum or a joint limit (docs/reaching.md). The search
// instead finds arm joints that put each tip on its goal, starting from the current arms and
// then from postures drawn within the limits (damped least squares, limits clamped), and keeps
// the one nearest the current posture whose straight joint path from it keeps every checked pair
// clear. The controller then leads the hand along that path's tip positions.
//
// A detour is for goals the direct way does not reach. DirectWayReaches rolls the reactive
// step out kinematically (each tip straight at its goal, a damper on the closest pair, the arm's
// redundancy pushing it apart); the controller searches only when that fails, and leaves a path
// as soon as it succeeds from where the hands are.
//
// Only the arm joints move (those between the upper body and each tip); the body, the head and
// the base keep their values. Sized once at construction; Search allocates nothing and never
// throws, and the same inputs give the same posture (the draws come from a fixed seed).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "pointguard/control/collision_gradient.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/hand.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/pseudo_inverse.h"
#include "pointguard/control/tasks.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::control {

// The joints between the upper body and `hand`'s tip (ascending): those that move the tip but
// not the upper body. Empty for a model without that end-effector.
std::vector<int> ArmJoints(const RobotModel& model, Hand hand);

struct GoalPostureOptions {
  int starts = 8;               // the current arm, then starts - 1 drawn within the limits
  int iterations = 40;          // damped least squares steps per start
  double tolerance_m = 0.001;   // m, a tip this close to its goal has reached it
  double damping = 0.05;        // m/rad, of the least squares step
  double limit_margin = 0.02;   // fraction of a joint's range kept from each limit
  double clearance_m = 0.01;    // m, every checked pair keeps more than this at the goal posture
  double path_clearance_m = 0.04;  // m, and this on the way (or the goal's own, when less)
  int path_checks = 16;         // postures checked along the straight joint path
  // The direct way's rollout (DirectWayReaches).
  double rollout_step_m = 0.02;     // m, the largest tip step
  int rollout_steps = 150;          // steps at most: 3 m at rollout_step_m
  double rollout_arrival_m = 0.01;  // m, a tip this close has got there
  double rollout_damper = 0.5;      // a step closes the closest pair by at most this of d - clearance_m
  double rollout_push = 1.0;        // of path_clearance_m - d, the redundancy's push apart per step
};

class GoalPostureSearch {
 public:
  GoalPostureSearch(const RobotModel& model, const GoalPostureOptions& options = {}, std::uint64_t seed = 1);

  // The arm joints of each hand (ascending): what the search varies.
  const std::vector<int>& arm_joints(Hand hand) const { return arm_joints_[HandIndex(hand)]; }

  // Searches a posture with each hand in `search` on its goal p_W_goal (the other hand's arm
  // keeps q's values). Returns true and writes it to q_goal (the rest of q copied) when one
  // exists whose joint path from q is clear; false (q_goal = q) otherwise.
  bool Search(const JointVector& q, const std::array<Eigen::Vector3d, kNumHands>& p_W_goal,
              const std::array<bool, kNumHands>& search, JointVector& q_goal);

  // Whether the reactive step's own way gets each hand in `hands` from q to p_W_goal: a rollout
  // in steps of at most rollout_step_m along the line to the goal (damped least squares over
  // the arm joints), where a step may close the closest checked pair by at most rollout_damper
  // of its distance beyond clearance_m (it slides instead), and the arm's redundancy pushes
  // that pair apart while it is within path_clearance_m. True when every tip comes within
  // rollout_arrival_m without a checked pair touching on the way. The other hand's arm keeps
  // q's values; allocation-free.
  bool DirectWayReaches(const JointVector& q, const std::array<Eigen::Vector3d, kNumHands>& p_W_goal,
                        const std::array<bool, kNumHands>& hands);

  // Postures evaluated by the last Search or DirectWayReaches (forward kinematics and
  // collision checks), for cost.
  int evaluations() const { return evaluations_; }

 private:
  static constexpr int kMaxStarts = 16;
  // (J J^T + damping^2 I)^-1 rhs, J_ restricted to `joints` (a 3 x 3 solve).
  Eigen::Vector3d SolveTip(const std::vector<int>& joints, const Eigen::Vector3d& rhs) const;
  // One arm's damped least squares from q_arm (arm joints of `hand` in q_work_).
  bool SolveArm(size_t h, const Eigen::Vector3d& p_W_goal);
  double Clearance(const JointVector& q);  // m, the closest checked pair at q
  bool PathClear(const JointVector& q_from, const JointVector& q_to, double at_start);

  const RobotModel& model_;
  GoalPostureOptions options_;
  std::mt19937_64 rng_;
  std::uint64_t seed_;
  std::array<int, kNumHands> tip_point_{-1, -1};
  std::array<std::vector<int>, kNumHands> arm_joints_;
  KinematicsWorkspace ws_;
  CollisionWorld world_;
  CollisionReport report_;
  PointJacobianBuffer J_;
  AvoidRow J_y_;  // the closest pair's normal Jacobian (DirectWayReaches)
  JointVector q_work_, q_candidate_;
  // Per hand: the arm solutions found (arm joint values, in arm_joints_ order) and their cost.
  std::array<std::array<JointVector, kMaxStarts>, kNumHands> solutions_;
  std::array<std::array<double, kMaxStarts>, kNumHands> cost_{};
  std::array<int, kNumHands> num_solutions_{};
  int evaluations_ = 0;
};

}  // namespace pointguard::control
