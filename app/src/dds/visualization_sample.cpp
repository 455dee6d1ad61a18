#include "pointguard/app/dds/visualization_sample.h"

#include <algorithm>
#include <cmath>

namespace pointguard::app::dds {

void FillVisualization(const control::Controller& controller, const Eigen::VectorXd& q, std::int64_t stamp_ns,
                       const std::array<std::optional<Eigen::Vector3d>, control::kNumHands>& p_W_true,
                       VisualizationSample* out) {
  out->stamp_ns = stamp_ns;
  const auto joints = static_cast<std::size_t>(std::max<Eigen::Index>(0, q.size()));
  out->joint_count = static_cast<std::uint32_t>(std::min(joints, VisualizationSample::kMaxJoints));
  for (std::uint32_t j = 0; j < out->joint_count; ++j) out->q[j] = q[static_cast<Eigen::Index>(j)];

  const control::CollisionWorld& world = controller.world();
  const auto segments = static_cast<std::size_t>(world.num_segments());
  out->segment_count = static_cast<std::uint32_t>(std::min(segments, VisualizationSample::kMaxSegments));
  std::uint32_t n = 0;
  for (std::uint32_t s = 0; s < out->segment_count; ++s) {
    const int segment = static_cast<int>(s);
    out->segment_enabled[s] = world.enabled(segment);
    for (const control::Primitive& p : world.WorldPrimitives(segment)) {
      if (n >= VisualizationSample::kMaxPrimitives) break;
      VisualPrimitive& v = out->primitives[n++];
      v.segment = static_cast<std::uint16_t>(s);
      v.capsule = p.kind == control::Primitive::Kind::kCapsule;
      v.radius = p.radius;
      v.a = p.a;
      v.b = p.b;
    }
  }
  out->primitive_count = n;

  const control::StepResult& r = controller.result();
  out->has_closest = r.num_evaluated > 0 && r.closest.segment_a >= 0 && r.closest.segment_b >= 0;
  if (out->has_closest) {
    out->closest = {static_cast<std::uint16_t>(r.closest.segment_a), static_cast<std::uint16_t>(r.closest.segment_b),
                    r.closest.distance};
    out->p_WA = r.closest.p_WA;
    out->p_WB = r.closest.p_WB;
  }
  out->near_count = static_cast<std::uint32_t>(std::min(r.yellow_pairs.size(), VisualizationSample::kMaxNearPairs));
  for (std::uint32_t i = 0; i < out->near_count; ++i) {
    const control::SegmentDistance& pair = r.yellow_pairs[i];
    out->near_pairs[i] = {static_cast<std::uint16_t>(std::max(pair.segment_a, 0)),
                          static_cast<std::uint16_t>(std::max(pair.segment_b, 0)), pair.distance};
  }
  for (std::size_t h = 0; h < out->hands.size(); ++h) {
    HandVisual& hand = out->hands[h];
    hand.has_goal = controller.has_target(control::kHands[h]);
    hand.p_W_goal = controller.target(control::kHands[h]);
    hand.has_true = p_W_true[h].has_value() && p_W_true[h]->allFinite();
    if (hand.has_true) hand.p_W_true = *p_W_true[h];
  }
}

}  // namespace pointguard::app::dds
