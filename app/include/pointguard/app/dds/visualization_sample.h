#pragma once
// What the control thread hands the visualisation publisher every tick: the joint values, every
// segment's primitives in W as the controller last evaluated them (the gaze capsules and a held
// object included, the walking legs where the pattern put them), the closest pair, the pairs in
// the yellow zone and each hand's goal. Fixed capacity, no pointers, so a hand-off is one copy;
// the publisher's own thread turns it into TF and markers.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "pointguard/app/dds/samples.h"
#include "pointguard/control/controller.h"

namespace pointguard::app::dds {

struct VisualPrimitive {
  std::uint16_t segment = 0;  // index into the publisher's segment names
  bool capsule = false;       // else a sphere at a
  double radius = 0.0;        // [m]
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // [m] in W
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // [m] in W, = a for a sphere
};

struct HandVisual {
  bool has_goal = false;
  Eigen::Vector3d p_W_goal = Eigen::Vector3d::Zero();  // [m] the controller's goal
  bool has_true = false;
  Eigen::Vector3d p_W_true = Eigen::Vector3d::Zero();  // [m] the true target, where known
};

// Invariant: joint_count, segment_count, primitive_count and near_count are within capacity;
// every primitive's segment < segment_count.
struct VisualizationSample {
  static constexpr std::size_t kMaxJoints = JointStateSample::kCapacity;
  static constexpr std::size_t kMaxSegments = 64;
  static constexpr std::size_t kMaxPrimitives = 96;
  static constexpr std::size_t kMaxNearPairs = CollisionStatusSample::kCapacity;

  std::int64_t stamp_ns = 0;  // wall clock, as every published stamp
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> q{};  // [rad] or [m]
  std::uint32_t segment_count = 0;
  std::array<bool, kMaxSegments> segment_enabled{};
  std::uint32_t primitive_count = 0;
  std::array<VisualPrimitive, kMaxPrimitives> primitives{};
  bool has_closest = false;
  CollisionPairSample closest;
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();  // [m] witness point on closest.segment_a
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // [m] on closest.segment_b
  std::uint32_t near_count = 0;
  std::array<CollisionPairSample, kMaxNearPairs> near_pairs{};  // every pair with d <= d_a
  std::array<HandVisual, control::kNumHands> hands{};  // right, left
};

// From the controller after its Step (q: the configuration it stepped at; `p_W_true` the true
// targets when the run knows them). Allocation-free and exception-free: the control thread
// calls it every tick. Capacities cut what does not fit.
void FillVisualization(const control::Controller& controller, const Eigen::VectorXd& q, std::int64_t stamp_ns,
                       const std::array<std::optional<Eigen::Vector3d>, control::kNumHands>& p_W_true,
                       VisualizationSample* out);

}  // namespace pointguard::app::dds
