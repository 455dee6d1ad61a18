#pragma once
// The parameters of the controller (units where declared; docs/controller.md says why each
// default has its value).

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "pointguard/control/robot_model.h"

namespace pointguard::control {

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

}  // namespace pointguard::control
