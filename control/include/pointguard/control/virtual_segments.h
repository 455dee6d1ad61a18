#pragma once
// Virtual segments of the paper's experiments 7 and 8: an object held by a hand (body schema),
// avoided like a robot segment, and a gaze capsule from the camera to each hand's goal
// (occlusion avoidance), which the arms must keep out of. All are reserved at set-up, so that
// run time only moves and toggles them.

#include <Eigen/Core>
#include <array>
#include <span>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/hand.h"

namespace pointguard::control {

struct GazeCapsuleParameters {
  double margin = 0.10;        // m, the capsule ends this short of its goal
  double radius = 0.03;        // m
  double grasp_radius = 0.15;  // m, a hand closer than this to its goal turns its capsule off
};

// The gaze capsule from the camera at p_WC to a hand's goal, ending `margin` short of it; false
// (and `capsule` untouched) when the hand is within grasp_radius (error_m) or the goal is too
// close to the camera. The one definition the controller and the loop's line-of-sight metric use.
bool GazeCapsule(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_W_goal, double error_m,
                 const GazeCapsuleParameters& p, Capsule& capsule);

class VirtualSegments {
 public:
  VirtualSegments() = default;
  // Adds to `world` an object segment on each hand's link, paired with every robot segment but
  // those on `held_links[h]` (the hand and its limb), and a gaze capsule per hand in W, paired
  // with every segment an avoidance joint moves (that segment first: p_1 of Eq. 2 on the limb).
  VirtualSegments(const RobotModel& model, CollisionWorld& world, const std::array<int, kNumHands>& hand_link,
                  const std::array<std::span<const int>, kNumHands>& held_links);

  // Returns false (and holds nothing) for a non-finite capsule or a radius <= 0.
  bool AttachObject(CollisionWorld& world, Hand hand, const Capsule& object_L);
  void DetachObject(CollisionWorld& world);

  void SetGazeCapsulesEnabled(bool enabled) { gaze_capsules_enabled_ = enabled; }
  bool gaze_capsules_enabled() const { return gaze_capsules_enabled_; }
  bool SetGazeOriginInB(const Eigen::Vector3d& p_B);
  void UseCameraForGaze() { has_fixed_origin_ = false; }
  bool has_fixed_origin() const { return has_fixed_origin_; }
  const Eigen::Vector3d& p_B_origin() const { return p_B_origin_; }

  // Places each hand's gaze capsule from p_WC to its goal, or switches it off (capsules off, no
  // goal, hand within grasp_radius of it, goal too close to the camera, or no origin).
  void UpdateGazeCapsules(CollisionWorld& world, const Eigen::Vector3d* p_WC,
                          const std::array<bool, kNumHands>& has_goal,
                          const std::array<Eigen::Vector3d, kNumHands>& p_W_goal,
                          const std::array<double, kNumHands>& error_m, const GazeCapsuleParameters& p,
                          std::array<bool, kNumHands>& on);

  int object_segment(Hand hand) const { return object_segment_[HandIndex(hand)]; }
  int gaze_segment(Hand hand) const { return gaze_segment_[HandIndex(hand)]; }

 private:
  std::array<int, kNumHands> object_segment_{};
  std::array<int, kNumHands> gaze_segment_{};
  int attached_object_ = -1;  // segment index, -1 when nothing is held
  bool gaze_capsules_enabled_ = false;
  bool has_fixed_origin_ = false;
  Eigen::Vector3d p_B_origin_ = Eigen::Vector3d::Zero();
};

}  // namespace pointguard::control
