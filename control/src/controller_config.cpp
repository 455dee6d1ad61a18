#include "pointguard/control/controller_config.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace pointguard::control {
namespace {

// The double fields of ControllerConfig, by name (README "controller" documents each).
struct NamedField {
  const char* name;
  double ControllerConfig::*field;
};
constexpr NamedField kFields[] = {
    {"dt", &ControllerConfig::dt},
    {"d_a", &ControllerConfig::d_a},
    {"d_b", &ControllerConfig::d_b},
    {"k", &ControllerConfig::k},
    {"task_gain", &ControllerConfig::task_gain},
    {"gaze_gain", &ControllerConfig::gaze_gain},
    {"max_task_speed", &ControllerConfig::max_task_speed},
    {"trajectory_speed", &ControllerConfig::trajectory_speed},
    {"trajectory_acceleration", &ControllerConfig::trajectory_acceleration},
    {"damping_epsilon", &ControllerConfig::damping_epsilon},
    {"max_damping", &ControllerConfig::max_damping},
    {"alpha_jc", &ControllerConfig::alpha_jc},
    {"alpha_ca", &ControllerConfig::alpha_ca},
    {"d_safe", &ControllerConfig::d_safe},
    {"torso_translation_mobility", &ControllerConfig::torso_translation_mobility},
    {"torso_rotation_mobility", &ControllerConfig::torso_rotation_mobility},
    {"head_mobility", &ControllerConfig::head_mobility},
    {"arm_mobility", &ControllerConfig::arm_mobility},
    {"gaze_task_weight", &ControllerConfig::gaze_task_weight},
    {"alpha_t", &ControllerConfig::alpha_t},
    {"avoidance_damping", &ControllerConfig::avoidance_damping},
    {"damper_speed", &ControllerConfig::damper_speed},
    {"damper_stop", &ControllerConfig::damper_stop},
    {"joint_limit_rate", &ControllerConfig::joint_limit_rate},
    {"gaze_margin", &ControllerConfig::gaze_margin},
    {"gaze_radius", &ControllerConfig::gaze_radius},
    {"grasp_radius", &ControllerConfig::grasp_radius},
    {"max_target_range", &ControllerConfig::max_target_range},
};

// The shortest text that reads back as x (0.1, not 0.10000000000000001).
std::string Num(double x) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return error == std::errc() ? std::string(buffer, end) : std::string("?");
}

}  // namespace

const char* AvoidanceModeName(AvoidanceMode mode) {
  return mode == AvoidanceMode::kPaper ? "paper" : "multi-pair";
}

bool ParseAvoidanceMode(std::string_view text, AvoidanceMode& mode) {
  if (text == "paper") {
    mode = AvoidanceMode::kPaper;
  } else if (text == "multi-pair") {
    mode = AvoidanceMode::kMultiPair;
  } else {
    return false;
  }
  return true;
}

bool ControllerConfig::Set(std::string_view name, double value) {
  if (name == "safety_filter") {
    safety_filter = value != 0.0;
    return true;
  }
  if (name == "contact_goals") {
    contact_goals = value != 0.0;
    return true;
  }
  for (const NamedField& f : kFields) {
    if (name == f.name) {
      this->*f.field = value;
      return true;
    }
  }
  return false;
}

ControllerConfig ControllerConfig::FromModel(const RobotModel& model) {
  ControllerConfig config;
  config.d_a = model.parameters().d_a;
  config.d_b = model.parameters().d_b;
  config.k = model.parameters().k;
  for (const auto& [name, value] : model.parameters().gains) {
    if (!config.Set(name, value)) {
      std::string known = "safety_filter, contact_goals";
      for (const NamedField& f : kFields) known += std::string(", ") + f.name;
      throw ModelError("parameters.gains." + name + ": unknown gain (known: " + known + ")");
    }
  }
  config.Validate();
  return config;
}

void ControllerConfig::Validate() const {
  for (const NamedField& f : kFields) {
    const double v = this->*f.field;
    if (!std::isfinite(v)) throw std::invalid_argument(std::string("controller config: ") + f.name + ": " + Num(v) + " is not finite");
  }
  auto require = [](bool ok, const char* field, double value, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("controller config: ") + field + ": " + Num(value) + " " + what);
  };
  // 10 kHz to 20 Hz: a smaller period makes a run of billions of ticks, a larger one is no
  // longer a velocity controller.
  require(dt >= 1e-4 && dt <= 0.05, "dt", dt, "s is not in [0.0001, 0.05]");
  require(d_b > 0.0, "d_b", d_b, "must be positive");
  require(d_a > d_b, "d_a", d_a, ("must exceed d_b (" + Num(d_b) + ")").c_str());
  require(d_a <= 0.5, "d_a", d_a, "m: a yellow zone wider than 0.5 m would make the whole body one zone");
  require(k > 0.0, "k", k, "must be positive");
  require(task_gain > 0.0, "task_gain", task_gain, "must be positive");
  require(gaze_gain >= 0.0, "gaze_gain", gaze_gain, "must not be negative");
  require(max_task_speed > 0.0, "max_task_speed", max_task_speed, "must be positive");
  require(trajectory_speed > 0.0, "trajectory_speed", trajectory_speed, "must be positive");
  require(trajectory_acceleration > 0.0, "trajectory_acceleration", trajectory_acceleration, "must be positive");
  require(damping_epsilon > 0.0, "damping_epsilon", damping_epsilon, "must be positive");
  require(max_damping > 0.0, "max_damping", max_damping, "must be positive");
  require(alpha_jc >= 0.0, "alpha_jc", alpha_jc, "must not be negative");
  require(alpha_ca >= 0.0, "alpha_ca", alpha_ca, "must not be negative");
  require(d_safe >= d_a, "d_safe", d_safe, ("must be at least d_a (" + Num(d_a) + ")").c_str());
  require(torso_translation_mobility >= 0.0, "torso_translation_mobility", torso_translation_mobility, "must not be negative");
  require(torso_rotation_mobility >= 0.0, "torso_rotation_mobility", torso_rotation_mobility, "must not be negative");
  require(head_mobility >= 0.0, "head_mobility", head_mobility, "must not be negative");
  require(arm_mobility > 0.0, "arm_mobility", arm_mobility, "must be positive");
  require(gaze_task_weight >= 0.0, "gaze_task_weight", gaze_task_weight, "must not be negative");
  require(alpha_t >= 0.0, "alpha_t", alpha_t, "must not be negative");
  require(avoidance_damping > 0.0, "avoidance_damping", avoidance_damping, "must be positive");
  require(damper_speed > 0.0, "damper_speed", damper_speed, "must be positive");
  require(damper_stop >= 0.0 && damper_stop < d_b, "damper_stop", damper_stop, "must be in [0, d_b)");
  require(joint_limit_rate > 0.0 && joint_limit_rate <= 1.0, "joint_limit_rate", joint_limit_rate, "must be in (0, 1]");
  require(gaze_margin >= 0.0, "gaze_margin", gaze_margin, "must not be negative");
  require(gaze_radius > 0.0, "gaze_radius", gaze_radius, "must be positive");
  require(grasp_radius >= 0.0, "grasp_radius", grasp_radius, "must not be negative");
  require(max_target_range > 0.0, "max_target_range", max_target_range, "must be positive");
  if (!optical_axis_L.allFinite() || optical_axis_L.norm() < 1e-9) {
    throw std::invalid_argument("controller config: optical_axis_L must be a finite non-zero vector");
  }
}

}  // namespace pointguard::control
