#pragma once
// What a controller does with a hand whose target is lost (perception only says that it is),
// shared by every loop that feeds a controller from perception: the in-process ClosedLoop
// and the DDS control node.
//
//   hold_last       the hand keeps its last goal (the default: a vision drop-out then moves
//                   nothing the operator did not see move);
//   return_to_rest  the hand's goal becomes its tip at the model's rest configuration.
//
// Either way the goal changes only on the lost event and again when a fresh target comes.
#include <array>
#include <string_view>

#include <Eigen/Core>

#include "pointguard/control/controller.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::app {

enum class LostTargetPolicy { kHoldLast, kReturnToRest };
std::string_view LostTargetPolicyName(LostTargetPolicy policy);  // "hold_last" | "return_to_rest"
// Throws std::invalid_argument naming the value for anything but those two names.
LostTargetPolicy ParseLostTargetPolicy(std::string_view name);

class LostTargetResponse {
 public:
  // Computes both hand tips (config.right_tip / left_tip) at the model's rest configuration,
  // in W with the heel where the rest configuration puts it.
  LostTargetResponse(const control::RobotModel& model, const control::ControllerConfig& config,
                     LostTargetPolicy policy);

  LostTargetPolicy policy() const { return policy_; }
  // The goal in W a lost hand is sent to, or nullptr to keep its current goal (hold_last).
  const Eigen::Vector3d* GoalWhenLost(control::Hand hand) const {
    return policy_ == LostTargetPolicy::kReturnToRest
               ? &p_W_rest_[static_cast<std::size_t>(hand)]
               : nullptr;
  }
  // The hand tip at the rest configuration [m, W].
  const Eigen::Vector3d& p_W_rest(control::Hand hand) const { return p_W_rest_[static_cast<std::size_t>(hand)]; }

 private:
  LostTargetPolicy policy_;
  std::array<Eigen::Vector3d, control::kNumHands> p_W_rest_;  // right, left
};

}  // namespace pointguard::app
