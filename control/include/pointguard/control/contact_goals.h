#pragma once
// Contact goals (the project's addition to the paper): a goal within d_a of the torso cannot be
// reached by the tip under Eq. 1-3 (F pushes the arm back out to d_a), so it becomes a contact:
// the hand's surface reaches for the goal (or, for a goal inside the torso, the closest point
// with d_b of clearance), and the hand's and forearm's pairs with the torso rest at that
// clearance instead of d_a. The dampers still hold every pair beyond d_s.

#include <Eigen/Core>
#include <array>
#include <span>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/hand.h"

namespace pointguard::control {

inline constexpr int kMaxLimbSegments = 4;     // per hand: the hand segment first
inline constexpr int kMaxContactSegments = 8;  // torso segments a hand may rest on

// One hand's contact goal this tick. Invariant: active or every point is zero.
struct ContactGoal {
  bool active = false;
  Eigen::Vector3d p_W_contact = Eigen::Vector3d::Zero();       // m, what the surface reaches for
  Eigen::Vector3d p_W_hand_surface = Eigen::Vector3d::Zero();  // m, the hand's point closest to it
  double rest = 0.0;  // m, the clearance the hand's torso pairs rest at
};

// What the contact goals read of a hand's target.
struct HandGoal {
  bool has_goal = false;
  Eigen::Vector3d p_W_goal = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_W_reference = Eigen::Vector3d::Zero();  // the trajectory's reference
};

struct ContactGoalParameters {
  bool enabled = true;
  double d_a = 0.04;           // m
  double d_b = 0.01;           // m
  double d_s = 0.004;          // m, the damper's stop distance
  double grasp_radius = 0.15;  // m, the reference must come this close to the goal first
};

class ContactGoals {
 public:
  // Each hand's limb segments (hand first) and the torso segments its hand segment is paired
  // with in `world`, in pair order.
  ContactGoals(const CollisionWorld& world, const std::array<std::span<const int>, kNumHands>& limb_segments,
               std::span<const int> torso_segments);

  // Engages a goal once the reference is within grasp_radius of it (a goal re-set every tick
  // restarts the line from the hand, so arrival alone would never come) and keeps it, with 5 mm
  // of hysteresis, until it leaves the torso's yellow zone. forward_W: the torso's forward axis,
  // the way out of a goal on a torso primitive's axis.
  void Update(const CollisionWorld& world, const std::array<HandGoal, kNumHands>& goals,
              const Eigen::Vector3d& forward_W, const ContactGoalParameters& p);

  const ContactGoal& goal(Hand hand) const { return goals_[HandIndex(hand)]; }
  bool any() const;
  // The rest distance of a pair: the goal's clearance for a contact pair, d_a for any other.
  double RestDistance(const SegmentDistance& pair, double d_a) const;
  // f(d_i) of a pair: Eq. 14, or over [d_s, rest] for a contact pair.
  double PairBlend(const SegmentDistance& pair, const ContactGoalParameters& p) const;

 private:
  struct ContactSet {
    std::array<int, kMaxLimbSegments> limb{-1, -1, -1, -1};
    std::array<int, kMaxContactSegments> torso{};
    int num_torso = 0;
  };
  std::array<ContactSet, kNumHands> sets_;
  std::array<ContactGoal, kNumHands> goals_;
};

}  // namespace pointguard::control
