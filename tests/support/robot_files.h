#pragma once
// The robot model files of the repository as data fixtures, for test suites below robot_sim
// (control): the YAML loader is robot_sim's, linked privately into pointguard_test_robot_files,
// so a control test sees control's headers only and cannot include one of robot_sim.
#include <string>

#include "pointguard/control/robot_model.h"

namespace pointguard::testing {

// robot_sim/models/<name>.yaml, e.g. "humanoid".
std::string RobotModelPath(const std::string& name);
control::RobotDescription LoadRobotDescriptionFile(const std::string& path);
control::RobotModel LoadRobotModelFile(const std::string& path);
// The repository's humanoid, loaded once.
const control::RobotModel& Humanoid();
// TALOS imported from its URDF (robot_sim/robots/talos/talos.yaml), loaded once.
const control::RobotModel& Talos();

}  // namespace pointguard::testing
