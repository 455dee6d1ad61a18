#include "pointguard/app/pipeline/lost_target.h"

#include <stdexcept>
#include <string>

#include "pointguard/control/kinematics.h"

namespace pointguard::app {

std::string_view LostTargetPolicyName(LostTargetPolicy policy) {
  return policy == LostTargetPolicy::kHoldLast ? "hold_last" : "return_to_rest";
}

LostTargetPolicy ParseLostTargetPolicy(std::string_view name) {
  if (name == "hold_last") return LostTargetPolicy::kHoldLast;
  if (name == "return_to_rest") return LostTargetPolicy::kReturnToRest;
  throw std::invalid_argument("lost target policy: '" + std::string(name) +
                              "' is neither hold_last nor return_to_rest");
}

LostTargetResponse::LostTargetResponse(const control::RobotModel& model, const control::ControllerConfig& config,
                                       LostTargetPolicy policy)
    : policy_(policy) {
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, model.rest_configuration(), ws);
  auto tip = [&](const std::string& name) {
    return ws.PointInWorld(model.points()[static_cast<std::size_t>(model.PointIndex(name))]);
  };
  p_W_rest_ = {tip(config.right_tip), tip(config.left_tip)};
}

}  // namespace pointguard::app
