#pragma once
// The collision-avoiding whole-body controller of the paper (Eq. 1-14), one Step() per 5 ms:
//
//   qdot = f(d) qdot_ca + (1 - f(d)) qdot_wbm                                   (Eq. 1)
//   qdot_wbm = J# rdot_task + N_wbm (xi_jc + xi_ca)                           (Eq. 8-13)
//   qdot_ca  = J_y# F + N_ca xi_t,  F = k (d_a - d)                            (Eq. 2-7)
//
// followed by the project's safety filter (safety_filter.h). The qp mode replaces Eq. 1-7 by one
// least-squares problem under the filter's constraints (task_qp.h). Each equation is a free function
// in the file named after it; docs/controller.md maps equations to functions and lists every
// parameter with its unit.
//
// Model/workspace split: the Controller is built once from a RobotModel (which must outlive
// it); it owns its kinematics workspace, collision world and every buffer. Step() and every
// run-time setter allocate nothing and never throw; the constructor throws on bad set-up.
//
//   Controller controller(model, ControllerConfig::FromModel(model));
//   controller.SetTarget(Hand::kRight, p_WT);
//   const StepResult& result = controller.Step(q);   // q += result.qdot * dt
//
// The robot's roles come from the model (robot_model.h): the base joints are never moved
// (walking sets them, paper Sec. IV-B 4), the two end-effectors are the hands, and without gaze
// joints or a camera the gaze task is off.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pointguard/control/avoidance_velocity.h"
#include "pointguard/control/blending.h"
#include "pointguard/control/collision_gradient.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/contact_goals.h"
#include "pointguard/control/dense_qp.h"
#include "pointguard/control/goal_posture.h"
#include "pointguard/control/controller_config.h"
#include "pointguard/control/hand.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/pointing.h"
#include "pointguard/control/pseudo_inverse.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/control/safety_filter.h"
#include "pointguard/control/target_trajectory.h"
#include "pointguard/control/task_qp.h"
#include "pointguard/control/tasks.h"
#include "pointguard/control/virtual_segments.h"

namespace pointguard::control {

// The outcome of SetTarget.
enum class TargetStatus {
  kAccepted,
  kClamped,   // farther than max_target_range from B: moved onto that sphere
  kRejected,  // not finite: the previous target stays
};
const char* TargetStatusName(TargetStatus status);

enum class StepStatus {
  kOk,
  kInvalidState,      // q had the wrong size or a non-finite entry: qdot = 0
  kNumericalFailure,  // a non-finite intermediate (never seen; the guard of last resort): qdot = 0
};
const char* StepStatusName(StepStatus status);

// Invariant: qdot is finite, zero on the heel joints, within the velocity limits, and keeps
// q + dt qdot inside the position limits. When num_evaluated > 0, closest is the closest
// evaluated pair and d == closest.distance; yellow_pairs holds every pair with d_i <= d_a.
struct StepResult {
  JointVector qdot;  // rad/s or m/s, one per joint (converts to Eigen::VectorXd)
  StepStatus status = StepStatus::kOk;

  int num_evaluated = 0;
  SegmentDistance closest;
  std::string_view closest_a;  // segment names (valid while the controller lives)
  std::string_view closest_b;
  double d = 0.0;       // m, closest distance (+inf when nothing is evaluated)
  double f = 0.0;       // blending coefficient, in [0, 1] (the qp mode reports it, blends nothing)
  double force = 0.0;   // m/s, the virtual force F of the closest pair
  Zone zone = Zone::kGreen;
  std::span<const SegmentDistance> yellow_pairs;
  int num_avoid_rows = 0;  // pairs used by collision avoidance this tick (qp: dampers active)

  std::array<Eigen::Vector3d, kNumHands> p_W_hand;       // m, hand tips
  std::array<Eigen::Vector3d, kNumHands> p_W_reference;  // m, trajectory references
  std::array<Eigen::Vector3d, kNumHands> p_W_target;     // m, goals
  std::array<double, kNumHands> error_m{};               // |hand tip - goal|
  // Pointing (pointing.h): the shoulder the angle is measured at, and whether the goal is a
  // pointing goal (the target lies beyond config().pointing_reach of the arm's length).
  std::array<Eigen::Vector3d, kNumHands> p_W_shoulder;   // m
  std::array<bool, kNumHands> pointing{};
  std::array<bool, kNumHands> gaze_capsule_on{};
  // The hand follows the joint path to a goal posture (goal_posture.h), not the straight line.
  std::array<bool, kNumHands> posture_path{};
  // A contact goal is active: the hand's surface point p_W_hand_surface reaches for
  // p_W_contact, the goal itself or, for a goal inside the torso, the closest point with d_b of
  // clearance (the hand tip's error_m then stays what it is). Both are zero while it is not.
  std::array<bool, kNumHands> contact{};
  std::array<Eigen::Vector3d, kNumHands> p_W_contact;       // m
  std::array<Eigen::Vector3d, kNumHands> p_W_hand_surface;  // m
  Eigen::Vector3d p_W_gaze = Eigen::Vector3d::Zero();    // m, the point the camera aims at
  double gaze_error_rad = 0.0;

  int damped_directions = 0;    // singular directions the task inverse damped
  QpResult qp;                  // the qp mode's solve (default in the other modes)
  SafetyFilterResult filter;
};

class Controller {
 public:
  // Throws ModelError for a model the controller cannot drive (too many joints, not two
  // end-effectors, no avoidance joint) and std::invalid_argument for a bad config.
  Controller(const RobotModel& model, const ControllerConfig& config);

  const RobotModel& model() const { return model_; }
  const ControllerConfig& config() const { return config_; }
  AvoidanceMode mode() const { return config_.mode; }
  void SetMode(AvoidanceMode mode) { config_.mode = mode; }

  // --- Run time: allocation-free, exception-free, between steps.
  // A new goal for a hand: the next Step starts a line from the hand's position to it. With
  // config().pointing, a target beyond the arm's reach makes a pointing goal (pointing.h) on the
  // shoulder-target ray, placed from the shoulder where the next Step finds it.
  TargetStatus SetTarget(Hand hand, const Eigen::Vector3d& p_WT);
  const Eigen::Vector3d& target(Hand hand) const { return target_[Index(hand)]; }
  bool has_target(Hand hand) const { return has_goal_[Index(hand)]; }
  // The point the camera aims at; without one it aims at the midpoint of the targets.
  TargetStatus SetGazePoint(const Eigen::Vector3d& p_W);
  void ClearGazePoint() { has_gaze_point_ = false; }
  // Occlusion avoidance: a capsule from the camera to each goal (paper experiment 8).
  void SetGazeCapsulesEnabled(bool enabled) { virtual_.SetGazeCapsulesEnabled(enabled); }
  bool gaze_capsules_enabled() const { return virtual_.gaze_capsules_enabled(); }
  // Where the capsules start: the model's camera point by default; cameras
  // fixed in B instead (a dataset's T_BS, a rig beside the robot) see from p_B, which moves
  // with B. Returns false (and changes nothing) for a non-finite point.
  bool SetGazeCapsuleOriginInB(const Eigen::Vector3d& p_B) { return virtual_.SetGazeOriginInB(p_B); }
  void UseHeadCameraForGazeCapsules() { virtual_.UseCameraForGaze(); }
  // Body schema: a capsule held by `hand`, in the hand link's frame (paper experiment 7).
  // Returns false (and holds nothing) for a non-finite capsule or a radius <= 0.
  bool AttachObject(Hand hand, const Capsule& object_L) { return virtual_.AttachObject(world_, hand, object_L); }
  void DetachObject() { virtual_.DetachObject(world_); }
  // Forget the goals: the next Step holds each hand where it is relative to B (a hand
  // without a goal keeps its place on the body, also while walking).
  void Reset();

  // The collision world (robot segments, the held objects, the gaze capsules). Walking
  // moves the leg segments through it (SetSegmentPose) between steps.
  CollisionWorld& world() { return world_; }
  const CollisionWorld& world() const { return world_; }
  const KinematicsWorkspace& kinematics() const { return kinematics_; }
  int object_segment(Hand hand) const { return virtual_.object_segment(hand); }
  int gaze_segment(Hand hand) const { return virtual_.gaze_segment(hand); }

  // One control period at configuration q (size N).
  const StepResult& Step(const Eigen::Ref<const Eigen::VectorXd>& q);
  const StepResult& result() const { return result_; }

 private:
  static constexpr int kTaskRows = 8;  // right hand (3), left hand (3), gaze (2)
  static constexpr int kHandRows = 6;  // without a gaze task
  static size_t Index(Hand hand) { return HandIndex(hand); }

  void UpdateTargets();
  void PlanPosturePath(const std::array<bool, kNumHands>& new_goal);
  void FollowPosturePath();
  void UpdateGazeCapsules();
  bool GazeOrigin(Eigen::Vector3d& p_WC) const;
  void ClearPointingGoalOfGazeCapsules(size_t h);
  void UpdateContactGoals();
  void SelectPairs();
  template <int Rows>
  void StepTasks(TaskSpace<Rows>& task);
  template <int Rows>
  void BuildTasks(TaskSpace<Rows>& task);
  void FillAvoidRows();
  void BuildConstraints();
  void NullspaceGradient(bool closest_pair_only);
  template <int Rows>
  void WholeBodyMotion(TaskSpace<Rows>& task);
  template <int Rows>
  void TaskQp(const TaskSpace<Rows>& task);
  template <int Rows>
  void CollisionAvoidance(const TaskSpace<Rows>& task);
  void Filter();
  void ScaleToVelocityLimits(JointVector& qdot) const;
  // The yellow row of `pair` in J_avoid_, or -1.
  int AvoidRowOf(const SegmentDistance& pair) const;
  ContactGoalParameters contact_parameters() const;

  const RobotModel& model_;
  ControllerConfig config_;
  int n_ = 0;
  std::array<int, kNumHands> tip_point_{};
  int camera_point_ = -1;  // -1 without a camera
  bool gaze_task_ = false;  // the model has a camera and gaze joints
  Eigen::Vector3d optical_axis_L_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d gaze_b1_L_, gaze_b2_L_;  // unit, perpendicular to the optical axis

  KinematicsWorkspace kinematics_;
  CollisionWorld world_;
  CollisionReport report_;
  ContactGoals contacts_;
  VirtualSegments virtual_;

  // Targets.
  std::array<TargetTrajectory, kNumHands> trajectory_;
  std::array<Eigen::Vector3d, kNumHands> target_;  // m, as SetTarget took it (the gaze looks there)
  std::array<Eigen::Vector3d, kNumHands> goal_;    // m, where the hand goes: the target or its pointing goal
  std::array<double, kNumHands> target_error_m_{};  // |hand tip - target|
  std::array<Arm, kNumHands> arm_;
  std::array<double, kNumHands> hand_radius_{};  // m, the thickest primitive of each hand's segment
  std::array<bool, kNumHands> pointing_{};  // goal_ is a pointing goal
  std::array<bool, kNumHands> has_goal_{};
  std::array<bool, kNumHands> goal_pending_{};
  std::array<bool, kNumHands> started_{};
  std::array<Eigen::Vector3d, kNumHands> p_B_hold_;  // m, where a hand without a goal stays, in B
  Eigen::Vector3d gaze_point_ = Eigen::Vector3d::Zero();
  bool has_gaze_point_ = false;

  // Goal postures (goal_posture.h): the straight joint path a far goal's hand follows.
  static constexpr double kMinPathDurationS = 0.5;
  static constexpr double kPathLagM = 0.15;    // m, a hand this far behind its path point stops it...
  static constexpr double kMinPathRate = 0.25;  // ...down to this fraction of its pace
  static constexpr int kPathRecheckTicks = 20;   // 0.1 s: how often a path tries the direct way
  static constexpr double kPathHandOverSpeed = 0.05;  // m/s, a path's hands turn to their goals below it
  int path_ticks_ = 0;
  bool path_braking_ = false;  // the direct way reaches: the hands brake before they turn to it
  std::array<Eigen::Vector3d, kNumHands> path_point_;  // m, each hand's path point last tick
  std::array<double, kNumHands> path_lag_m_{};
  GoalPostureSearch posture_search_;
  KinematicsWorkspace path_kinematics_;
  JointVector path_start_, path_goal_, q_path_;
  double path_time_s_ = 0.0;
  double path_duration_s_ = 0.0;
  std::array<bool, kNumHands> on_path_{};

  // Per-joint constants.
  JointVector controlled_;      // 1 for joints the controller moves, 0 for the base
  JointVector avoidance_;       // 1 for the joints collision avoidance may use
  JointVector base_mobility_;   // W^-1 by joint role (0 on the base)
  JointVector mobility_;        // this tick's W^-1: base_mobility_ scaled down near the limits
  JointVector avoid_mobility_;  // mobility_ restricted to the avoidance joints
  JointVector q_centre_;

  // Step buffers.
  JointVector q_;
  TaskSpace<kTaskRows> task_;       // with the gaze task
  TaskSpace<kHandRows> hand_task_;  // without it
  PointJacobianBuffer J_point_;
  PointJacobianBuffer J_omega_;
  AvoidanceBuffers avoidance_buffers_;
  AvoidJacobian J_avoid_;  // J_y of each yellow pair over the controlled joints
  AvoidJacobian J_force_;  // the same rows on the avoidance joints only
  AvoidRow J_y_;           // a pair's J_y on the avoidance joints (Eq. 13)
  AvoidVector avoid_distance_;
  AvoidVector avoid_drift_;  // m/s, d-dot of each row from segment motion no joint explains (walking legs)
  AvoidVector avoid_weight_;
  AvoidVector avoid_force_;
  JointVector xi_, xi_t_, qdot_wbm_, qdot_ca_, qdot_blend_;
  JointVector lo_, hi_;
  DamperJacobian G_damper_;  // the safety filter's rows: J_avoid_'s, then the damper-only ones
  DamperVector h_;
  DenseQp qp_;
  DenseQp::Matrix H_qp_;
  TaskSpace<kTaskRows>::Vector qp_row_weight_;  // the qp objective's weights (task_qp.h)
  JointVector qp_joint_weight_;
  JointVector c_qp_;
  std::vector<SegmentDistance> yellow_;  // sized at construction; num_yellow_ are valid
  int num_yellow_ = 0;
  int num_rows_ = 0;  // rows of J_avoid_: the yellow pairs, closest first, at most kMaxAvoidRows
  StepResult result_;
};

}  // namespace pointguard::control
