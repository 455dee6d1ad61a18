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
  kQp,         // no blend: the tasks as a least-squares objective under the dampers and limits
};
const char* AvoidanceModeName(AvoidanceMode mode);
// "paper", "multi-pair" or "qp"; returns false for anything else.
bool ParseAvoidanceMode(std::string_view text, AvoidanceMode& mode);

// How Validate checks a field on its own (relations between fields are in the rule's name).
enum class FieldRule {
  kNone,
  kPositive,     // "must be positive"
  kNonNegative,  // "must not be negative"
  kPeriod,       // dt in [1e-4, 0.05] s: 10 kHz to 20 Hz
  kYellowZone,   // d_a above d_b and at most 0.5 m
  kAtLeastDa,    // d_safe >= d_a
  kBelowDb,      // damper_stop in [0, d_b)
  kFraction,     // in (0, 1]
};

// What the field visitor passes with each field.
struct FieldSpec {
  const char* unit;  // SI unit, "" for a ratio or a switch
  FieldRule rule = FieldRule::kNone;
};

// Every parameter of the controller, declared once: VisitFields below lists each with its unit
// and rule, and Set, Validate, FromModel and the JSON of a run derive from that list.
// docs/controller.md says why each default has its value.
struct ControllerConfig {
  double dt = 0.005;  // s, the control period (paper: 5 ms)
  // Blending and virtual force (paper Sec. IV-A), from the model file's parameters.
  double d_a = 0.04;  // m
  double d_b = 0.01;  // m
  double k = 10.0;    // 1/s
  AvoidanceMode mode = AvoidanceMode::kQp;  // reaches the most goals (docs/reaching.md)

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
  double torso_translation_mobility = 0.05;  // W^-1 of the prismatic body joints
  double torso_rotation_mobility = 0.3;      // W^-1 of the revolute body joints
  double head_mobility = 1.0;        // W^-1 of the gaze joints
  double arm_mobility = 1.0;         // W^-1 of the limb joints
  double gaze_task_weight = 0.2;     // W_t of the gaze rows in xi_t (Eq. 5)

  // Collision avoidance (Eq. 2-7).
  double alpha_t = 12.0;             // 1/s per unit task error, step width of the target potential (Eq. 7)
  double avoidance_damping = 0.02;   // m/rad, mu of J_y# = J_y^T / (J_y J_y^T + mu^2 / w)

  // The qp mode (task_qp.h): the damping of its least-squares objective (like the task
  // inverse's) and the weight that ties each tick's velocity to the last one's.
  double qp_damping = 0.02;          // m/rad
  double qp_smoothing = 0.02;        // m^2, weight of |qdot - the last tick's qdot|^2 (rad/s)
  double qp_gaze_weight = 0.002;     // m^2/rad^2, the gaze rows and the gaze joints against the hands

  // Safety filter (the project's addition; safety_filter.h).
  bool safety_filter = true;
  double damper_speed = 0.5;         // m/s, approach speed allowed at d = d_a
  double damper_stop = 0.004;        // m, d_s: the distance the damper never lets a pair cross
  double joint_limit_rate = 0.5;     // fraction of the distance to a limit allowed per tick

  // Contact goals (the project's addition; contact_goals.h).
  bool contact_goals = true;

  // Virtual segments (paper experiments 7 and 8).
  double gaze_margin = 0.10;         // m, the gaze capsule ends this short of its target
  double gaze_radius = 0.03;         // m, radius of the gaze capsule
  double grasp_radius = 0.15;        // m, hand-target distance below which its capsule is off
  double max_target_range = 3.0;     // m from B's origin; farther targets are clamped

  // Pointing (pointing.h): a target farther from the shoulder than pointing_reach times the
  // arm's length becomes a goal on the shoulder-target ray at that distance.
  bool pointing = false;
  double pointing_reach = 0.9;       // fraction of the arm's length (elbow still bent)

  // Goal postures (goal_posture.h): a goal farther than posture_search_distance from its hand
  // (not a pointing goal) that the direct way does not reach is reached along the straight
  // joint path to a searched posture, whose largest joint moves at posture_path_speed, until
  // the direct way reaches from where the hand is; without a clear one, along the straight line.
  bool goal_posture_search = true;
  double posture_search_distance = 0.15;  // m
  double posture_path_speed = 1.0;        // rad/s (m/s for a prismatic arm joint)

  // The model's hand tips and camera as FromModel found them, for callers that look the points
  // up; the controller itself reads the model's end-effectors and camera.
  std::string right_tip = "r_hand_tip";
  std::string left_tip = "l_hand_tip";
  std::string camera = "camera";
  Eigen::Vector3d optical_axis_L = Eigen::Vector3d::UnitX();  // camera axis in its link frame

  // d_a, d_b and k from the model's parameters and any named gain of `parameters.gains`
  // (names as the fields above). Throws ModelError for an unknown gain name.
  static ControllerConfig FromModel(const RobotModel& model);
  // Sets a number or switch (0 is off) by name; false when the name is unknown.
  bool Set(std::string_view name, double value);
  // Throws std::invalid_argument naming the field and value of an inconsistent config.
  void Validate() const;

  // Calls v(name, member, spec) for every field of a (const) config, in one fixed order: the
  // numbers, then the switches, then the mode.
  template <typename Config, typename Visitor>
  static void VisitFields(Config& c, Visitor&& v) {
    v("dt", c.dt, FieldSpec{"s", FieldRule::kPeriod});
    v("d_a", c.d_a, FieldSpec{"m", FieldRule::kYellowZone});
    v("d_b", c.d_b, FieldSpec{"m", FieldRule::kPositive});
    v("k", c.k, FieldSpec{"1/s", FieldRule::kPositive});
    v("task_gain", c.task_gain, FieldSpec{"1/s", FieldRule::kPositive});
    v("gaze_gain", c.gaze_gain, FieldSpec{"1/s", FieldRule::kNonNegative});
    v("max_task_speed", c.max_task_speed, FieldSpec{"m/s", FieldRule::kPositive});
    v("trajectory_speed", c.trajectory_speed, FieldSpec{"m/s", FieldRule::kPositive});
    v("trajectory_acceleration", c.trajectory_acceleration, FieldSpec{"m/s^2", FieldRule::kPositive});
    v("damping_epsilon", c.damping_epsilon, FieldSpec{"m", FieldRule::kPositive});
    v("max_damping", c.max_damping, FieldSpec{"m", FieldRule::kPositive});
    v("alpha_jc", c.alpha_jc, FieldSpec{"1/s", FieldRule::kNonNegative});
    v("alpha_ca", c.alpha_ca, FieldSpec{"1/s", FieldRule::kNonNegative});
    v("d_safe", c.d_safe, FieldSpec{"m", FieldRule::kAtLeastDa});
    v("torso_translation_mobility", c.torso_translation_mobility, FieldSpec{"", FieldRule::kNonNegative});
    v("torso_rotation_mobility", c.torso_rotation_mobility, FieldSpec{"", FieldRule::kNonNegative});
    v("head_mobility", c.head_mobility, FieldSpec{"", FieldRule::kNonNegative});
    v("arm_mobility", c.arm_mobility, FieldSpec{"", FieldRule::kPositive});
    v("gaze_task_weight", c.gaze_task_weight, FieldSpec{"", FieldRule::kNonNegative});
    v("alpha_t", c.alpha_t, FieldSpec{"1/s", FieldRule::kNonNegative});
    v("avoidance_damping", c.avoidance_damping, FieldSpec{"m", FieldRule::kPositive});
    v("qp_damping", c.qp_damping, FieldSpec{"m", FieldRule::kPositive});
    v("qp_smoothing", c.qp_smoothing, FieldSpec{"m^2", FieldRule::kNonNegative});
    v("qp_gaze_weight", c.qp_gaze_weight, FieldSpec{"m^2/rad^2", FieldRule::kPositive});
    v("damper_speed", c.damper_speed, FieldSpec{"m/s", FieldRule::kPositive});
    v("damper_stop", c.damper_stop, FieldSpec{"m", FieldRule::kBelowDb});
    v("joint_limit_rate", c.joint_limit_rate, FieldSpec{"", FieldRule::kFraction});
    v("gaze_margin", c.gaze_margin, FieldSpec{"m", FieldRule::kNonNegative});
    v("gaze_radius", c.gaze_radius, FieldSpec{"m", FieldRule::kPositive});
    v("grasp_radius", c.grasp_radius, FieldSpec{"m", FieldRule::kNonNegative});
    v("max_target_range", c.max_target_range, FieldSpec{"m", FieldRule::kPositive});
    v("pointing_reach", c.pointing_reach, FieldSpec{"", FieldRule::kFraction});
    v("posture_search_distance", c.posture_search_distance, FieldSpec{"m", FieldRule::kNonNegative});
    v("posture_path_speed", c.posture_path_speed, FieldSpec{"rad/s", FieldRule::kPositive});
    v("safety_filter", c.safety_filter, FieldSpec{""});
    v("contact_goals", c.contact_goals, FieldSpec{""});
    v("pointing", c.pointing, FieldSpec{""});
    v("goal_posture_search", c.goal_posture_search, FieldSpec{""});
    v("mode", c.mode, FieldSpec{""});
  }
};

}  // namespace pointguard::control
