#pragma once
// Shared by the control tests: the repository's humanoid and random configurations in its
// joint ranges.
#include <random>

#include "pointguard/control/robot_model.h"
#include "support/robot_files.h"

namespace pointguard::control::testing {

using ::pointguard::testing::Humanoid;  // one entity, however a test names it

// Uniform in [lower, upper] for every joint.
inline Eigen::VectorXd RandomConfiguration(const RobotModel& model, std::mt19937_64& rng) {
  Eigen::VectorXd q(model.num_joints());
  for (int j = 0; j < model.num_joints(); ++j) {
    q[j] = std::uniform_real_distribution<double>(model.joint(j).lower, model.joint(j).upper)(rng);
  }
  return q;
}

}  // namespace pointguard::control::testing
