#include "pointguard/control/collision_world.h"

#include <cassert>
#include <limits>
#include <stdexcept>

namespace pointguard::control {

CollisionReport::CollisionReport(int capacity) : near_(static_cast<size_t>(capacity)) {}

CollisionWorld::CollisionWorld(const RobotModel& model, int extra_segments, int extra_primitives,
                               int extra_pairs)
    : num_links_(model.num_joints()) {
  size_t num_primitives = 0;
  for (const Segment& s : model.segments()) num_primitives += s.primitives.size();
  segments_.reserve(model.segments().size() + static_cast<size_t>(extra_segments));
  primitives_S_.reserve(num_primitives + static_cast<size_t>(extra_primitives));
  primitives_W_.reserve(primitives_S_.capacity());
  pairs_.reserve(model.collision_pairs().size() + static_cast<size_t>(extra_pairs));
  for (const Segment& s : model.segments()) {
    segments_.push_back({s.name, s.link, static_cast<int>(primitives_S_.size()),
                         static_cast<int>(s.primitives.size()), true, Eigen::Isometry3d::Identity()});
    primitives_S_.insert(primitives_S_.end(), s.primitives.begin(), s.primitives.end());
  }
  primitives_W_ = primitives_S_;
  pairs_.assign(model.collision_pairs().begin(), model.collision_pairs().end());
}

int CollisionWorld::AddSegment(std::string_view name, int link, std::span<const Primitive> primitives,
                               bool enabled) {
  const std::string quoted = "'" + std::string(name) + "'";
  if (FindSegment(name) >= 0) throw std::runtime_error("collision world: segment " + quoted + " already exists");
  if (link < kWorld || link >= num_links_) {
    throw std::runtime_error("collision world: segment " + quoted + ": link " + std::to_string(link) + " does not exist");
  }
  if (primitives.empty()) throw std::runtime_error("collision world: segment " + quoted + " has no primitives");
  if (segments_.size() == segments_.capacity() ||
      primitives_S_.size() + primitives.size() > primitives_S_.capacity()) {
    throw std::runtime_error("collision world: no room reserved for segment " + quoted +
                             "; raise extra_segments / extra_primitives");
  }
  for (const Primitive& p : primitives) {
    if (!(p.radius > 0.0)) throw std::runtime_error("collision world: segment " + quoted + ": radius must be positive");
  }
  segments_.push_back({std::string(name), link, static_cast<int>(primitives_S_.size()),
                       static_cast<int>(primitives.size()), enabled, Eigen::Isometry3d::Identity()});
  primitives_S_.insert(primitives_S_.end(), primitives.begin(), primitives.end());
  primitives_W_.insert(primitives_W_.end(), primitives.begin(), primitives.end());
  return num_segments() - 1;
}

void CollisionWorld::AddPair(int a, int b) {
  if (a < 0 || b < 0 || a >= num_segments() || b >= num_segments() || a == b) {
    throw std::runtime_error("collision world: pair (" + std::to_string(a) + ", " + std::to_string(b) +
                             ") does not name two different segments");
  }
  if (pairs_.size() == pairs_.capacity()) {
    throw std::runtime_error("collision world: no room reserved for another pair; raise extra_pairs");
  }
  pairs_.push_back({a, b});
}

int CollisionWorld::FindSegment(std::string_view name) const {
  for (size_t i = 0; i < segments_.size(); ++i) {
    if (segments_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void CollisionWorld::SetEnabled(int s, bool enabled) {
  assert(s >= 0 && s < num_segments());
  segments_[static_cast<size_t>(s)].enabled = enabled;
}

void CollisionWorld::SetLink(int s, int link) {
  assert(s >= 0 && s < num_segments() && link >= kWorld && link < num_links_);
  segments_[static_cast<size_t>(s)].link = link;
}

void CollisionWorld::SetSegmentPose(int s, const Eigen::Isometry3d& X_LS) {
  assert(s >= 0 && s < num_segments());
  segments_[static_cast<size_t>(s)].X_LS = X_LS;
}

void CollisionWorld::SetSegmentVelocity(int s, const Eigen::Vector3d& v_L, const Eigen::Vector3d& w_L) {
  assert(s >= 0 && s < num_segments());
  Entry& e = segments_[static_cast<size_t>(s)];
  e.v_L = v_L;
  e.w_L = w_L;
  e.moving = !v_L.isZero(0.0) || !w_L.isZero(0.0);
}

Eigen::Vector3d CollisionWorld::SegmentPointVelocity(int s, const Eigen::Vector3d& p_W) const {
  const Entry& e = segments_[static_cast<size_t>(s)];
  if (!e.moving) return Eigen::Vector3d::Zero();
  return e.v_W + e.w_W.cross(p_W - e.p_WLo);
}

void CollisionWorld::SetPrimitive(int s, int k, const Primitive& primitive_S) {
  assert(s >= 0 && s < num_segments() && k >= 0 && k < num_primitives(s));
  Primitive& p = primitives_S_[static_cast<size_t>(segments_[static_cast<size_t>(s)].first + k)];
  p = primitive_S;
  if (p.kind == Primitive::Kind::kSphere) p.b = p.a;
}

void CollisionWorld::UpdatePoses(const KinematicsWorkspace& ws) {
  // Disabled segments too (it costs little), so that Distance() is current for every segment.
  for (Entry& e : segments_) {
    const Eigen::Isometry3d& X_WL = ws.X_WL(e.link);
    const Eigen::Isometry3d X_WS = X_WL * e.X_LS;
    if (e.moving) {
      e.v_W = X_WL.linear() * e.v_L;
      e.w_W = X_WL.linear() * e.w_L;
      e.p_WLo = X_WL.translation();
    }
    for (int k = e.first; k < e.first + e.count; ++k) {
      const Primitive& p_S = primitives_S_[static_cast<size_t>(k)];
      Primitive& p_W = primitives_W_[static_cast<size_t>(k)];
      p_W.kind = p_S.kind;
      p_W.radius = p_S.radius;
      p_W.a = X_WS * p_S.a;
      p_W.b = p_S.kind == Primitive::Kind::kSphere ? p_W.a : Eigen::Vector3d(X_WS * p_S.b);
    }
  }
}

std::span<const Primitive> CollisionWorld::WorldPrimitives(int s) const {
  const Entry& e = segments_[static_cast<size_t>(s)];
  return {primitives_W_.data() + e.first, static_cast<size_t>(e.count)};
}

SegmentDistance CollisionWorld::Distance(int a, int b) const {
  const Entry& ea = segments_[static_cast<size_t>(a)];
  const Entry& eb = segments_[static_cast<size_t>(b)];
  SegmentDistance best;
  best.segment_a = a;
  best.segment_b = b;
  best.link_a = ea.link;
  best.link_b = eb.link;
  best.distance = std::numeric_limits<double>::infinity();
  for (int i = ea.first; i < ea.first + ea.count; ++i) {
    for (int k = eb.first; k < eb.first + eb.count; ++k) {
      const SignedDistance d =
          PrimitiveDistance(primitives_W_[static_cast<size_t>(i)], primitives_W_[static_cast<size_t>(k)]);
      if (d.distance < best.distance) {
        best.distance = d.distance;
        best.p_WA = d.p_A;
        best.p_WB = d.p_B;
        best.nhat_BA_W = d.nhat_BA;
      }
    }
  }
  return best;
}

void CollisionWorld::Evaluate(std::span<const SegmentPair> pairs, double threshold,
                              CollisionReport& report) const {
  report.num_evaluated = 0;
  report.num_near_ = 0;
  report.truncated = false;
  report.closest = SegmentDistance{};
  report.closest.distance = std::numeric_limits<double>::infinity();
  for (const SegmentPair& pair : pairs) {
    if (!segments_[static_cast<size_t>(pair.a)].enabled || !segments_[static_cast<size_t>(pair.b)].enabled) continue;
    const SegmentDistance d = Distance(pair.a, pair.b);
    ++report.num_evaluated;
    if (d.distance < report.closest.distance) report.closest = d;
    if (d.distance < threshold) {
      if (report.num_near_ < report.capacity()) {
        report.near_[static_cast<size_t>(report.num_near_++)] = d;
      } else {
        report.truncated = true;
      }
    }
  }
}

}  // namespace pointguard::control
