#include "pointguard/control/pointing.h"

namespace pointguard::control {

Arm ArmOf(const RobotModel& model, const EndEffector& end_effector) {
  const std::span<const int> chain = model.support(end_effector.link);  // root first, ends at the tip's link
  Arm arm;
  for (const int j : chain) {
    if (model.joint(j).role != JointRole::kLimb) continue;
    if (arm.shoulder_link == kWorld) {
      arm.shoulder_link = j;
    } else {
      arm.length_m += model.joint(j).X_PJ0.translation().norm();
    }
  }
  if (arm.shoulder_link == kWorld) return arm;
  arm.length_m += model.points()[static_cast<size_t>(end_effector.tip_point)].p_LP.norm();
  return arm;
}

}  // namespace pointguard::control
