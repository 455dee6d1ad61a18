#pragma once
// The collision-avoiding whole-body controller of the paper (Eq. 1-14), one Step() per 5 ms:
//
//   qdot = f(d) qdot_ca + (1 - f(d)) qdot_wbm                                   (Eq. 1)
//   qdot_wbm = J# rdot_task + N_wbm (xi_jc + xi_ca)                           (Eq. 8-13)
//   qdot_ca  = J_y# F + N_ca xi_t,  F = k (d_a - d)                            (Eq. 2-7)
//
// followed by the project's safety filter (safety_filter.h). README "controller" gives every
// equation as implemented, every gain and the reason for its value.
//
// Model/workspace split: the Controller is built once from a RobotModel (which must outlive
// it); it owns its kinematics workspace, collision world and every buffer. Step() and every
// run-time setter allocate nothing and never throw; the constructor throws on bad set-up.
//
//   Controller controller(model, ControllerConfig::FromModel(model));
//   controller.SetTarget(Hand::kRight, p_WT);
//   const StepResult& result = controller.Step(q);   // q += result.qdot * dt
//
// The heel DOFs (group "heel") are never moved: walking sets them (paper Sec. IV-B 4).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pointguard/control/blending.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/pseudo_inverse.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/control/safety_filter.h"
#include "pointguard/control/target_trajectory.h"

namespace pointguard::control {

enum class Hand { kRight = 0, kLeft = 1 };
inline constexpr int kNumHands = 2;
inline constexpr std::array<Hand, kNumHands> kHands = {Hand::kRight, Hand::kLeft};
inline const char* HandName(Hand hand) { return hand == Hand::kRight ? "right" : "left"; }

// How collision avoidance chooses its pairs.
enum class AvoidanceMode {
  kPaper,      // the single closest pair, as published
  kMultiPair,  // every pair in the yellow zone, each weighted by its own f(d_i) (paper Sec. V)
};
const char* AvoidanceModeName(AvoidanceMode mode);
// "paper" or "multi-pair"; returns false for anything else.
bool ParseAvoidanceMode(std::string_view text, AvoidanceMode& mode);

// Every parameter of the controller. Units in the comments; README "controller" says why
// each default has its value.
struct ControllerConfig {
  double dt = 0.005;  // s, the control period (paper: 5 ms)
  // Blending and virtual force (paper Sec. IV-A), from the model file's parameters.
  double d_a = 0.04;  // m
  double d_b = 0.01;  // m
  double k = 10.0;    // 1/s
  AvoidanceMode mode = AvoidanceMode::kMultiPair;

  // Whole-body motion (Eq. 8-13).
  double task_gain = 8.0;            // 1/s, hand position feedback on the reference
  double gaze_gain = 4.0;            // 1/s, gaze angle feedback
  double max_task_speed = 1.0;       // m/s, saturation of the hand feedback
  double trajectory_speed = 0.4;     // m/s, cruise speed of the target line
  double trajectory_acceleration = 2.0;  // m/s^2
  double damping_epsilon = 0.04;     // m/rad, singular value below which the inverse damps
  double max_damping = 0.04;         // m/rad, damping at a singularity
  double alpha_jc = 0.3;             // 1/s, joint-centre step width (Eq. 12)
  double alpha_ca = 3.0;             // 1/s, collision-gradient step width (Eq. 13)
  double d_safe = 0.10;              // m, xi_ca acts on pairs closer than this (Eq. 13)
  double torso_translation_mobility = 0.05;  // W^-1 of the prismatic virtual-link joints
  double torso_rotation_mobility = 0.3;      // W^-1 of the revolute virtual-link joints
  double head_mobility = 1.0;        // W^-1 of the head joints
  double arm_mobility = 1.0;         // W^-1 of the arm joints
  double gaze_task_weight = 0.2;     // W_t of the gaze rows in xi_t (Eq. 5)

  // Collision avoidance (Eq. 2-7).
  double alpha_t = 12.0;             // 1/(m s) ... step width of the target potential (Eq. 7)
  double avoidance_damping = 0.02;   // m/rad, mu of J_y# = J_y^T / (J_y J_y^T + mu^2 / w)

  // Safety filter (the project's addition; safety_filter.h).
  bool safety_filter = true;
  double damper_speed = 0.5;         // m/s, approach speed allowed at d = d_a
  double damper_stop = 0.004;        // m, d_s: the distance the damper never lets a pair cross
  double joint_limit_rate = 0.5;     // fraction of the distance to a limit allowed per tick

  // Contact goals (the project's addition; README "controller"): a goal closer than d_a to the
  // torso, or inside it, is reached with the hand's surface instead of its tip, and the hand's
  // and forearm's pairs with the torso are held at the goal's clearance instead of d_a.
  bool contact_goals = true;

  // Virtual segments (paper experiments 7 and 8).
  double gaze_margin = 0.10;         // m, the gaze capsule ends this short of its target
  double gaze_radius = 0.03;         // m, radius of the gaze capsule
  double grasp_radius = 0.15;        // m, hand-target distance below which its capsule is off
  double max_target_range = 3.0;     // m from B's origin; farther targets are clamped

  // Named model points.
  std::string right_tip = "r_hand_tip";
  std::string left_tip = "l_hand_tip";
  std::string camera = "camera";
  Eigen::Vector3d optical_axis_L = Eigen::Vector3d::UnitX();  // camera axis in its link frame

  // d_a, d_b and k from the model's parameters and any named gain of `parameters.gains`
  // (names as the fields above). Throws ModelError for an unknown gain name.
  static ControllerConfig FromModel(const RobotModel& model);
  // Sets a field by name; false when the name is unknown.
  bool Set(std::string_view name, double value);
  // Throws std::invalid_argument naming the field and value of an inconsistent config.
  void Validate() const;
};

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
  Eigen::VectorXd qdot;  // rad/s or m/s, one per joint
  StepStatus status = StepStatus::kOk;

  int num_evaluated = 0;
  SegmentDistance closest;
  std::string_view closest_a;  // segment names (valid while the controller lives)
  std::string_view closest_b;
  double d = 0.0;       // m, closest distance (+inf when nothing is evaluated)
  double f = 0.0;       // blending coefficient, in [0, 1]
  double force = 0.0;   // m/s, the virtual force F of the closest pair
  Zone zone = Zone::kGreen;
  std::span<const SegmentDistance> yellow_pairs;
  int num_avoid_rows = 0;  // pairs used by collision avoidance this tick

  std::array<Eigen::Vector3d, kNumHands> p_W_hand;       // m, hand tips
  std::array<Eigen::Vector3d, kNumHands> p_W_reference;  // m, trajectory references
  std::array<Eigen::Vector3d, kNumHands> p_W_target;     // m, goals
  std::array<double, kNumHands> error_m{};               // |hand tip - goal|
  std::array<bool, kNumHands> gaze_capsule_on{};
  // A contact goal is active: the hand's surface point p_W_hand_surface reaches for
  // p_W_contact, the goal itself or, for a goal inside the torso, the closest point with d_b of
  // clearance (the hand tip's error_m then stays what it is). Both are zero while it is not.
  std::array<bool, kNumHands> contact{};
  std::array<Eigen::Vector3d, kNumHands> p_W_contact;       // m
  std::array<Eigen::Vector3d, kNumHands> p_W_hand_surface;  // m
  Eigen::Vector3d p_W_gaze = Eigen::Vector3d::Zero();    // m, the point the camera aims at
  double gaze_error_rad = 0.0;

  int damped_directions = 0;    // singular directions the task inverse damped
  SafetyFilterResult filter;
};

class Controller {
 public:
  // Throws ModelError for a model the controller cannot drive (too many joints, missing
  // points or groups) and std::invalid_argument for a bad config.
  Controller(const RobotModel& model, const ControllerConfig& config);

  const RobotModel& model() const { return model_; }
  const ControllerConfig& config() const { return config_; }
  AvoidanceMode mode() const { return config_.mode; }
  void SetMode(AvoidanceMode mode) { config_.mode = mode; }

  // --- Run time: allocation-free, exception-free, between steps.
  // A new goal for a hand: the next Step starts a line from the hand's position to it.
  TargetStatus SetTarget(Hand hand, const Eigen::Vector3d& p_WT);
  const Eigen::Vector3d& target(Hand hand) const { return goal_[Index(hand)]; }
  bool has_target(Hand hand) const { return has_goal_[Index(hand)]; }
  // The point the camera aims at; without one it aims at the midpoint of the goals.
  TargetStatus SetGazePoint(const Eigen::Vector3d& p_W);
  void ClearGazePoint() { has_gaze_point_ = false; }
  // Occlusion avoidance: a capsule from the camera to each goal (paper experiment 8).
  void SetGazeCapsulesEnabled(bool enabled) { gaze_capsules_enabled_ = enabled; }
  bool gaze_capsules_enabled() const { return gaze_capsules_enabled_; }
  // Where the capsules start: the head's camera point (config.camera) by default; cameras
  // fixed in B instead (a dataset's T_BS, a rig beside the robot) see from p_B, which moves
  // with B. Returns false (and changes nothing) for a non-finite point.
  bool SetGazeCapsuleOriginInB(const Eigen::Vector3d& p_B);
  void UseHeadCameraForGazeCapsules() { has_fixed_gaze_origin_ = false; }
  // Body schema: a capsule held by `hand`, in the hand link's frame (paper experiment 7).
  // Returns false (and holds nothing) for a non-finite capsule or a radius <= 0.
  bool AttachObject(Hand hand, const Capsule& object_L);
  void DetachObject();
  // Forget the goals: the next Step holds each hand where it is relative to B (a hand
  // without a goal keeps its place on the body, also while walking).
  void Reset();

  // The collision world (robot segments, the held objects, the gaze capsules). Walking
  // moves the leg segments through it (SetSegmentPose) between steps.
  CollisionWorld& world() { return world_; }
  const CollisionWorld& world() const { return world_; }
  const KinematicsWorkspace& kinematics() const { return kinematics_; }
  int object_segment(Hand hand) const { return object_segment_[Index(hand)]; }
  int gaze_segment(Hand hand) const { return gaze_segment_[Index(hand)]; }

  // One control period at configuration q (size N).
  const StepResult& Step(const Eigen::Ref<const Eigen::VectorXd>& q);
  const StepResult& result() const { return result_; }

 private:
  static constexpr int kTaskRows = 8;  // right hand (3), left hand (3), gaze (2)
  static size_t Index(Hand hand) { return static_cast<size_t>(hand); }

  void UpdateMobility();
  void ScaleToVelocityLimits(JointVector& qdot) const;
  void UpdateGazeCapsules();
  void BuildTasks();
  void WholeBodyMotion();
  void CollisionAvoidance();
  void FillAvoidRows();
  void Filter();
  void UpdateContactGoals();
  // The rest distance of a pair: the goal's clearance for a contact pair, d_a for any other.
  double RestDistance(const SegmentDistance& pair) const;
  // f(d_i) of a pair: the paper's zones, or [d_s, rest] for a contact pair.
  double PairBlend(const SegmentDistance& pair) const;

  const RobotModel& model_;
  ControllerConfig config_;
  int n_ = 0;
  std::array<int, kNumHands> tip_point_{};
  int camera_point_ = -1;
  Eigen::Vector3d gaze_b1_L_, gaze_b2_L_;  // unit, perpendicular to the optical axis

  KinematicsWorkspace kinematics_;
  CollisionWorld world_;
  CollisionReport report_;
  std::array<int, kNumHands> object_segment_{};
  std::array<int, kNumHands> gaze_segment_{};
  bool gaze_capsules_enabled_ = false;
  bool has_fixed_gaze_origin_ = false;
  Eigen::Vector3d p_B_gaze_origin_ = Eigen::Vector3d::Zero();
  int attached_object_ = -1;  // segment index, -1 when nothing is held

  // Targets.
  std::array<TargetTrajectory, kNumHands> trajectory_;
  std::array<Eigen::Vector3d, kNumHands> goal_;
  std::array<bool, kNumHands> has_goal_{};
  std::array<bool, kNumHands> goal_pending_{};
  std::array<bool, kNumHands> started_{};

  // Contact goals: per hand, its own segments (hand, forearm) and the torso segments it is
  // paired with (those on the upper-body link), found at construction.
  static constexpr int kMaxContactSegments = 8;
  struct ContactSet {
    std::array<int, 2> limb{-1, -1};
    std::array<int, kMaxContactSegments> torso{};
    int num_torso = 0;
  };
  std::array<ContactSet, kNumHands> contact_set_;
  std::array<double, kNumHands> contact_rest_{};  // m, the clearance the contact pairs rest at
  std::array<Eigen::Vector3d, kNumHands> p_B_hold_;  // m, where a hand without a goal stays, in B
  Eigen::Vector3d gaze_point_ = Eigen::Vector3d::Zero();
  bool has_gaze_point_ = false;

  // Per-joint constants.
  JointVector controlled_;      // 1 for joints the controller moves, 0 for the heel
  JointVector avoidance_;       // 1 for the joints collision avoidance may use
  JointVector base_mobility_;   // W^-1 by joint group (0 on the heel)
  JointVector mobility_;        // this tick's W^-1: base_mobility_ scaled down near the limits
  JointVector avoid_mobility_;  // mobility_ restricted to the avoidance joints
  JointVector q_centre_;

  // Step buffers.
  JointVector q_;
  RowsJacobian<kTaskRows> J_task_;
  Eigen::Matrix<double, kTaskRows, 1> e_task_;     // task error (m, m, rad)
  Eigen::Matrix<double, kTaskRows, 1> rdot_task_;  // commanded task velocity
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> J_point_;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> J_omega_;
  SelectivelyDampedInverse<kTaskRows> task_inverse_;
  RowDampedInverse avoid_inverse_;
  RowDampedInverse force_inverse_;
  AvoidJacobian J_avoid_;  // full rows over the controlled joints
  AvoidJacobian J_force_;  // the same rows on the avoidance joints only
  AvoidVector avoid_distance_;
  AvoidVector avoid_drift_;  // m/s, d-dot of each row from segment motion no joint explains (walking legs)
  AvoidVector avoid_weight_;
  AvoidVector avoid_force_;
  JointVector xi_, qdot_wbm_, qdot_ca_, qdot_blend_, qdot_out_, tmp_;
  JointVector lo_, hi_;
  AvoidJacobian G_;
  AvoidVector h_;
  std::vector<SegmentDistance> yellow_;  // sized at construction; num_yellow_ are valid
  int num_yellow_ = 0;
  int num_rows_ = 0;  // rows of J_avoid_: the yellow pairs, closest first, at most kMaxAvoidRows
  StepResult result_;
};

}  // namespace pointguard::control
