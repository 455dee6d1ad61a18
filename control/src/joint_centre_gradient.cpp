#include "pointguard/control/joint_centre_gradient.h"

#include <algorithm>
#include <cmath>

namespace pointguard::control {

void JointCentreGradient(const JointVector& q, const JointVector& q_centre, const JointVector& controlled,
                         double alpha_jc, JointVector& xi_jc) {
  xi_jc = -alpha_jc * (q - q_centre).cwiseProduct(controlled);
}

void JointLimitMobility(const RobotModel& model, const JointVector& q, const JointVector& base_mobility,
                        JointVector& mobility) {
  for (int j = 0; j < model.num_joints(); ++j) {
    if (base_mobility[j] == 0.0) {
      mobility[j] = 0.0;
      continue;
    }
    const double l = model.lower_limits()[j], u = model.upper_limits()[j];
    const double to_upper = std::max(u - q[j], 1e-9), to_lower = std::max(q[j] - l, 1e-9);
    const double gradient = (u - l) * (u - l) * (2.0 * q[j] - u - l) / (4.0 * to_upper * to_upper * to_lower * to_lower);
    mobility[j] = base_mobility[j] / (1.0 + std::abs(gradient));
  }
}

}  // namespace pointguard::control
