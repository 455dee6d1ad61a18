#pragma once
// Reading the robot model YAML file (robot_sim/models/humanoid.yaml documents the format).
// Everything here is set-up code: it allocates and throws RobotModelFileError, whose message
// starts with the file name and the line of the offending field, then names the field path
// and the value, e.g. "humanoid.yaml:57: joints[4].parent: 'l_elbow_x' is not a joint".

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "pointguard/control/robot_model.h"

namespace pointguard::robot_sim {

class RobotModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a YAML document; `source` names it in messages (usually the file name).
control::RobotDescription ParseRobotDescription(std::string_view yaml_text, std::string_view source);
// Parses and validates: the model's own checks (cycles, unknown names, limits, radii, ...)
// are reported with the file name and line too.
control::RobotModel ParseRobotModel(std::string_view yaml_text, std::string_view source);

// Either kind of model file: the native YAML, or a robot file naming a URDF (robot_model's
// IsRobotFile), which is imported (its warnings are `pointguard model check`'s to show; its
// errors are RobotModelFileError too, naming the file, field and value).
control::RobotDescription LoadRobotDescription(const std::filesystem::path& file);
control::RobotModel LoadRobotModel(const std::filesystem::path& file);

// The repository's humanoid, robot_sim/models/humanoid.yaml, found from the environment
// variable POINTGUARD_SOURCE_DIR, then upwards from the working directory and from the
// running executable. Throws RobotModelFileError naming the places searched.
std::filesystem::path DefaultRobotModelPath();

}  // namespace pointguard::robot_sim
