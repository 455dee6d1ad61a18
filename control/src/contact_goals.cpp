#include "pointguard/control/contact_goals.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pointguard/control/blending.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHysteresis = 0.005;  // m

// The point of primitive p's axis (its centre for a sphere) closest to x.
Vector3d ClosestOnAxis(const Primitive& p, const Vector3d& x) { return ClosestPointsOnSegments(p.a, p.b, x, x).c1; }

}  // namespace

ContactGoals::ContactGoals(const CollisionWorld& world,
                           const std::array<std::span<const int>, kNumHands>& limb_segments,
                           std::span<const int> torso_segments) {
  for (size_t h = 0; h < kNumHands; ++h) {
    ContactSet& set = sets_[h];
    for (size_t k = 0; k < limb_segments[h].size() && k < set.limb.size(); ++k) set.limb[k] = limb_segments[h][k];
    const int hand_segment = set.limb[0];
    for (const SegmentPair& pair : world.pairs()) {
      if (hand_segment < 0 || (pair.a != hand_segment && pair.b != hand_segment)) continue;
      const int other = pair.a == hand_segment ? pair.b : pair.a;
      const bool torso = std::find(torso_segments.begin(), torso_segments.end(), other) != torso_segments.end();
      if (!torso || set.num_torso == kMaxContactSegments) continue;
      set.torso[static_cast<size_t>(set.num_torso++)] = other;
    }
  }
}

bool ContactGoals::any() const {
  return std::any_of(goals_.begin(), goals_.end(), [](const ContactGoal& g) { return g.active; });
}

double ContactGoals::RestDistance(const SegmentDistance& pair, double d_a) const {
  for (size_t h = 0; h < kNumHands; ++h) {
    if (!goals_[h].active) continue;
    const ContactSet& set = sets_[h];
    for (const int limb : set.limb) {
      if (limb < 0 || (pair.segment_a != limb && pair.segment_b != limb)) continue;
      const int other = pair.segment_a == limb ? pair.segment_b : pair.segment_a;
      for (int k = 0; k < set.num_torso; ++k) {
        if (set.torso[static_cast<size_t>(k)] == other) return goals_[h].rest;
      }
    }
  }
  return d_a;
}

double ContactGoals::PairBlend(const SegmentDistance& pair, const ContactGoalParameters& p) const {
  const double rest = RestDistance(pair, p.d_a);
  return rest < p.d_a ? BlendingCoefficient(pair.distance, rest, p.d_s) : BlendingCoefficient(pair.distance, p.d_a, p.d_b);
}

void ContactGoals::Update(const CollisionWorld& world, const std::array<HandGoal, kNumHands>& goals,
                          const Vector3d& forward_W, const ContactGoalParameters& p) {
  for (size_t h = 0; h < kNumHands; ++h) {
    const ContactSet& set = sets_[h];
    ContactGoal& out = goals_[h];
    const bool was_contact = out.active;
    out.active = false;
    out.p_W_contact.setZero();
    out.p_W_hand_surface.setZero();
    if (!p.enabled || !goals[h].has_goal || set.limb[0] < 0) continue;
    const bool near_goal = (goals[h].p_W_reference - goals[h].p_W_goal).norm() <= p.grasp_radius;
    if (!was_contact && !near_goal) continue;
    const Vector3d& T = goals[h].p_W_goal;
    double clearance = kInf;
    for (int k = 0; k < set.num_torso; ++k) {
      for (const Primitive& prim : world.WorldPrimitives(set.torso[static_cast<size_t>(k)])) {
        clearance = std::min(clearance, (T - ClosestOnAxis(prim, T)).norm() - prim.radius);
      }
    }
    if (!(clearance < p.d_a + (was_contact ? kHysteresis : 0.0))) continue;
    // C: the goal, or for a goal closer than d_b the closest point of the torso inflated by d_b.
    Vector3d C = T;
    if (clearance < p.d_b) {
      double best = kInf;
      for (int k = 0; k < set.num_torso; ++k) {
        for (const Primitive& prim : world.WorldPrimitives(set.torso[static_cast<size_t>(k)])) {
          const Vector3d c = ClosestOnAxis(prim, T);
          const Vector3d out_dir = (T - c).norm() > 1e-9 ? Vector3d((T - c).normalized()) : forward_W;
          Vector3d candidate = c + out_dir * (prim.radius + p.d_b);
          // In a crease between primitives the projection onto one lands inside another: push
          // it out of each in turn (a few passes converge on the union's inflated surface).
          bool clear = false;
          for (int pass = 0; pass < 4 && !clear; ++pass) {
            clear = true;
            for (int m = 0; m < set.num_torso; ++m) {
              for (const Primitive& q : world.WorldPrimitives(set.torso[static_cast<size_t>(m)])) {
                const Vector3d cq = ClosestOnAxis(q, candidate);
                const double reach = q.radius + p.d_b;
                if ((candidate - cq).norm() >= reach - 1e-9) continue;
                clear = false;
                const Vector3d away = (candidate - cq).norm() > 1e-9 ? Vector3d((candidate - cq).normalized()) : out_dir;
                candidate = cq + away * reach;
              }
            }
          }
          if (clear && (candidate - T).norm() < best) {
            best = (candidate - T).norm();
            C = candidate;
          }
        }
      }
      if (!(best < kInf)) continue;  // no clear point (a degenerate torso): reach with the tip
    }
    // The hand's surface point closest to C.
    double best = kInf;
    for (const Primitive& prim : world.WorldPrimitives(set.limb[0])) {
      const Vector3d axis = ClosestOnAxis(prim, C);
      const Vector3d to_C = C - axis;
      const double gap = to_C.norm() - prim.radius;
      if (gap < best) {
        best = gap;
        out.p_W_hand_surface = to_C.norm() > 1e-9 ? Vector3d(axis + to_C * (prim.radius / to_C.norm())) : axis;
      }
    }
    out.p_W_contact = C;
    out.rest = std::max(p.d_b, clearance);
    out.active = true;
  }
}

}  // namespace pointguard::control
