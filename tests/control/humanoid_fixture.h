#pragma once
// Shared by the control tests: the repository's humanoid and random configurations in its
// joint ranges.
#include <random>

#include "pointguard/control/robot_model.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::control::testing {

inline const RobotModel& Humanoid() {
  static const RobotModel model =
      robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml");
  return model;
}

// Uniform in [lower, upper] for every joint.
inline Eigen::VectorXd RandomConfiguration(const RobotModel& model, std::mt19937_64& rng) {
  Eigen::VectorXd q(model.num_joints());
  for (int j = 0; j < model.num_joints(); ++j) {
    q[j] = std::uniform_real_distribution<double>(model.joint(j).lower, model.joint(j).upper)(rng);
  }
  return q;
}

}  // namespace pointguard::control::testing
