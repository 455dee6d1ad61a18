#include "support/robot_files.h"

#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::testing {

std::string RobotModelPath(const std::string& name) {
  return std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/" + name + ".yaml";
}

control::RobotDescription LoadRobotDescriptionFile(const std::string& path) { return robot_sim::LoadRobotDescription(path); }

control::RobotModel LoadRobotModelFile(const std::string& path) { return robot_sim::LoadRobotModel(path); }

const control::RobotModel& Humanoid() {
  static const control::RobotModel model = LoadRobotModelFile(RobotModelPath("humanoid"));
  return model;
}

const control::RobotModel& Talos() {
  static const control::RobotModel model =
      LoadRobotModelFile(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/robots/talos/talos.yaml");
  return model;
}

}  // namespace pointguard::testing
