#include "pointguard/app/pipeline/lost_target.h"

#include "pointguard/control/kinematics.h"

namespace pointguard::app {

LostTargetResponse::LostTargetResponse(const control::RobotModel& model, const control::ControllerConfig& config,
                                       perception::LostTargetPolicy policy)
    : policy_(policy) {
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, model.rest_configuration(), ws);
  auto tip = [&](const std::string& name) {
    return ws.PointInWorld(model.points()[static_cast<std::size_t>(model.PointIndex(name))]);
  };
  p_W_rest_ = {tip(config.right_tip), tip(config.left_tip)};
}

}  // namespace pointguard::app
