#include "pointguard/app/dds/controller_samples.h"

#include <algorithm>
#include <cmath>

namespace pointguard::app::dds {
namespace {

CollisionPairSample ToPair(const control::SegmentDistance& pair) {
  return {static_cast<std::uint16_t>(std::max(pair.segment_a, 0)),
          static_cast<std::uint16_t>(std::max(pair.segment_b, 0)), pair.distance};
}

}  // namespace

std::vector<std::string> JointNames(const control::RobotModel& model) {
  std::vector<std::string> names;
  for (const auto& joint : model.joints()) names.push_back(joint.name);
  return names;
}

std::vector<std::string> SegmentNames(const control::CollisionWorld& world) {
  std::vector<std::string> names;
  for (int s = 0; s < world.num_segments(); ++s) names.push_back(world.segment_name(s));
  return names;
}

void FillJointState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, std::int64_t stamp_ns,
                    JointStateSample* out) {
  const auto n = static_cast<std::size_t>(std::min<Eigen::Index>(q.size(), JointStateSample::kCapacity));
  out->stamp_ns = stamp_ns;
  out->joint_count = static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<Eigen::Index>(i);
    out->position[i] = q[j];
    out->velocity[i] = j < qdot.size() ? qdot[j] : 0.0;
  }
}

void FillCollisionStatus(const control::StepResult& result, const Eigen::Isometry3d& X_BW,
                         std::int64_t stamp_ns, CollisionStatusSample* out) {
  out->stamp_ns = stamp_ns;
  out->closest = ToPair(result.closest);
  out->closest.distance = std::isfinite(result.d) ? result.d : result.closest.distance;
  out->blending = result.f;
  out->virtual_force = result.force;
  out->zone = static_cast<Zone>(static_cast<std::uint8_t>(result.zone));
  out->p_B1 = X_BW * result.closest.p_WA;
  out->p_B2 = X_BW * result.closest.p_WB;
  const std::size_t n = std::min(result.yellow_pairs.size(), CollisionStatusSample::kCapacity);
  out->yellow_count = static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < n; ++i) out->yellow_pairs[i] = ToPair(result.yellow_pairs[i]);
}

}  // namespace pointguard::app::dds
