#include "pointguard/control/virtual_segments.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace pointguard::control {

using Eigen::Vector3d;

bool GazeCapsule(const Vector3d& p_WC, const Vector3d& p_W_goal, double error_m, const GazeCapsuleParameters& p,
                 Capsule& capsule) {
  if (!(error_m > p.grasp_radius)) return false;
  const Vector3d line = p_W_goal - p_WC;
  const double length = line.norm();
  if (length <= p.margin + 1e-3) return false;
  capsule = {p_WC, p_W_goal - line * (p.margin / length), p.radius};
  return true;
}

VirtualSegments::VirtualSegments(const RobotModel& model, CollisionWorld& world,
                                 const std::array<int, kNumHands>& hand_link,
                                 const std::array<std::span<const int>, kNumHands>& held_links) {
  const Primitive placeholder = Primitive::MakeCapsule({Vector3d::Zero(), Vector3d::UnitX() * 0.01, 0.01});
  const int num_robot_segments = world.num_segments();
  for (const Hand hand : kHands) {
    const size_t h = HandIndex(hand);
    const int s = world.AddSegment(std::string(HandName(hand)) + "_object", hand_link[h], {&placeholder, 1}, false);
    object_segment_[h] = s;
    for (int other = 0; other < num_robot_segments; ++other) {
      const int other_link = world.segment_link(other);
      if (std::find(held_links[h].begin(), held_links[h].end(), other_link) == held_links[h].end()) {
        world.AddPair(s, other);
      }
    }
  }
  for (const Hand hand : kHands) {
    const int s = world.AddSegment(std::string("gaze_") + HandName(hand), kWorld, {&placeholder, 1}, false);
    gaze_segment_[HandIndex(hand)] = s;
    for (int other = 0; other < num_robot_segments; ++other) {
      const int other_link = world.segment_link(other);
      bool limb = false;
      for (const int j : model.avoidance_joints()) limb = limb || model.Moves(j, other_link);
      if (limb) world.AddPair(other, s);
    }
  }
}

bool VirtualSegments::AttachObject(CollisionWorld& world, Hand hand, const Capsule& object_L) {
  DetachObject(world);
  if (!object_L.a.allFinite() || !object_L.b.allFinite() || !(object_L.radius > 0.0) ||
      !std::isfinite(object_L.radius)) {
    return false;
  }
  const int s = object_segment_[HandIndex(hand)];
  world.SetPrimitive(s, 0, Primitive::MakeCapsule(object_L));
  world.SetEnabled(s, true);
  attached_object_ = s;
  return true;
}

void VirtualSegments::DetachObject(CollisionWorld& world) {
  if (attached_object_ >= 0) world.SetEnabled(attached_object_, false);
  attached_object_ = -1;
}

bool VirtualSegments::SetGazeOriginInB(const Vector3d& p_B) {
  if (!p_B.allFinite()) return false;
  p_B_origin_ = p_B;
  has_fixed_origin_ = true;
  return true;
}

void VirtualSegments::UpdateGazeCapsules(CollisionWorld& world, const Vector3d* p_WC,
                                         const std::array<bool, kNumHands>& has_goal,
                                         const std::array<Vector3d, kNumHands>& p_W_goal,
                                         const std::array<double, kNumHands>& error_m,
                                         const GazeCapsuleParameters& p, std::array<bool, kNumHands>& on) {
  for (size_t h = 0; h < kNumHands; ++h) {
    const int s = gaze_segment_[h];
    Capsule capsule;
    const bool enabled = p_WC != nullptr && gaze_capsules_enabled_ && has_goal[h] &&
                         GazeCapsule(*p_WC, p_W_goal[h], error_m[h], p, capsule);
    if (enabled) world.SetPrimitive(s, 0, Primitive::MakeCapsule(capsule));
    world.SetEnabled(s, enabled);
    on[h] = enabled;
  }
}

}  // namespace pointguard::control
