#include "pointguard/control/collision_world.h"

#include <cassert>
#include <limits>
#include <stdexcept>

namespace pointguard::control {

CollisionReport::CollisionReport(int capacity)
    : near_(static_cast<size_t>(capacity)), near_primitives_(static_cast<size_t>(capacity)) {}

CollisionWorld::CollisionWorld(const RobotModel& model, int extra_segments, int extra_primitives,
                               int extra_pairs)
    : num_links_(model.num_joints()) {
  size_t num_primitives = 0;
  for (const Segment& s : model.segments()) num_primitives += s.primitives.size();
  segments_.reserve(model.segments().size() + static_cast<size_t>(extra_segments));
  primitives_S_.reserve(num_primitives + static_cast<size_t>(extra_primitives));
  primitives_W_.reserve(primitives_S_.capacity());
  bounds_W_.reserve(primitives_S_.capacity());
  bound_r_S_.reserve(primitives_S_.capacity());
  pairs_.reserve(model.collision_pairs().size() + static_cast<size_t>(extra_pairs));
  for (const Segment& s : model.segments()) {
    segments_.push_back({s.name, s.link, static_cast<int>(primitives_S_.size()),
                         static_cast<int>(s.primitives.size()), true, Eigen::Isometry3d::Identity()});
    primitives_S_.insert(primitives_S_.end(), s.primitives.begin(), s.primitives.end());
  }
  primitives_W_ = primitives_S_;
  bounds_W_.resize(primitives_W_.size());
  bound_r_S_.resize(primitives_W_.size());
  for (Entry& e : segments_) ComputeBounds(e);
  pairs_.assign(model.collision_pairs().begin(), model.collision_pairs().end());
}

void CollisionWorld::ComputeBounds(Entry& e) {
  if (e.count == 0) return;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int k = e.first; k < e.first + e.count; ++k) {
    const Primitive& p = primitives_S_[static_cast<size_t>(k)];
    const Eigen::Vector3d c = 0.5 * (p.a + p.b);
    const double r = 0.5 * (p.b - p.a).norm() + p.radius;
    bound_r_S_[static_cast<size_t>(k)] = r;
    lo = lo.cwiseMin(c - Eigen::Vector3d::Constant(r));
    hi = hi.cwiseMax(c + Eigen::Vector3d::Constant(r));
  }
  e.bound_c_S = 0.5 * (lo + hi);
  e.bound_r_S = 0.0;
  for (int k = e.first; k < e.first + e.count; ++k) {
    const Primitive& p = primitives_S_[static_cast<size_t>(k)];
    e.bound_r_S = std::max(e.bound_r_S, (0.5 * (p.a + p.b) - e.bound_c_S).norm() + bound_r_S_[static_cast<size_t>(k)]);
  }
  // primitives_W_ is not posed yet (a new segment): bound nothing until UpdatePoses.
  SetUnbounded(e.bound_W);
  for (int k = e.first; k < e.first + e.count; ++k) SetUnbounded(bounds_W_[static_cast<size_t>(k)]);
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
  bounds_W_.resize(primitives_W_.size());
  bound_r_S_.resize(primitives_W_.size());
  ComputeBounds(segments_.back());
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
  segments_[static_cast<size_t>(s)].X_LS_identity = X_LS.matrix() == Eigen::Matrix4d::Identity();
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
  Entry& e = segments_[static_cast<size_t>(s)];
  Primitive& p = primitives_S_[static_cast<size_t>(e.first + k)];
  p = primitive_S;
  if (p.kind == Primitive::Kind::kSphere) p.b = p.a;
  // primitives_W_ keeps the old primitive until UpdatePoses: ComputeBounds culls nothing of e
  // until then.
  ComputeBounds(e);
}

void CollisionWorld::UpdatePoses(const KinematicsWorkspace& ws) {
  // Disabled segments too (it costs little), so that Distance() is current for every segment.
  for (Entry& e : segments_) {
    const Eigen::Isometry3d& X_WL = ws.X_WL(e.link);
    // Most segments sit at their link's frame; the product would be X_WL exactly.
    const Eigen::Isometry3d X_WS = e.X_LS_identity ? X_WL : X_WL * e.X_LS;
    const Eigen::Matrix3d R_WS = X_WS.linear();
    const Eigen::Vector3d p_WS = X_WS.translation();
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
      p_W.a.noalias() = R_WS * p_S.a;
      p_W.a += p_WS;
      if (p_S.kind == Primitive::Kind::kSphere) {
        p_W.b = p_W.a;
      } else {
        p_W.b.noalias() = R_WS * p_S.b;
        p_W.b += p_WS;
      }
    }
    e.bound_W.lo_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    e.bound_W.hi_W = -e.bound_W.lo_W;
    for (int k = e.first; k < e.first + e.count; ++k) {
      const Primitive& p_W = primitives_W_[static_cast<size_t>(k)];
      Bound& bound = bounds_W_[static_cast<size_t>(k)];
      bound.c_W = 0.5 * (p_W.a + p_W.b);
      bound.r = bound_r_S_[static_cast<size_t>(k)];
      SetBox(p_W, bound);
      e.bound_W.lo_W = e.bound_W.lo_W.cwiseMin(bound.lo_W);
      e.bound_W.hi_W = e.bound_W.hi_W.cwiseMax(bound.hi_W);
    }
    e.bound_W.c_W.noalias() = R_WS * e.bound_c_S;
    e.bound_W.c_W += p_WS;
    e.bound_W.r = e.bound_r_S;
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
  auto distance = [&](int i, int k) {
    return PrimitiveDistance(primitives_W_[static_cast<size_t>(i)], primitives_W_[static_cast<size_t>(k)]);
  };
  auto take = [&](const SignedDistance& d) {
    best.distance = d.distance;
    best.p_WA = d.p_A;
    best.p_WB = d.p_B;
    best.nhat_BA_W = d.nhat_BA;
  };
  if (ea.count == 0 || eb.count == 0) return best;
  if (ea.count == 1 && eb.count == 1) {
    take(distance(ea.first, eb.first));
    return best;
  }
  // Multi-primitive segments (a fitted torso against a fitted arm: a dozen primitive pairs):
  // the pair of nearest bounding spheres goes first, so that its distance lets the bounds skip
  // most of the others. A bound is below the distance it bounds by more than rounding, so a
  // skipped pair could not even tie: the result is the index-order first minimum, as in one
  // ordered pass.
  int seed_i = ea.first, seed_k = eb.first;
  double seed_bound = std::numeric_limits<double>::infinity();
  for (int i = ea.first; i < ea.first + ea.count; ++i) {
    const Bound& bi = bounds_W_[static_cast<size_t>(i)];
    for (int k = eb.first; k < eb.first + eb.count; ++k) {
      const Bound& bk = bounds_W_[static_cast<size_t>(k)];
      const double sphere = (bi.c_W - bk.c_W).norm() - bi.r - bk.r;
      if (sphere < seed_bound) {
        seed_bound = sphere;
        seed_i = i;
        seed_k = k;
      }
    }
  }
  take(distance(seed_i, seed_k));
  const int count_b = eb.count;
  const int seed_order = (seed_i - ea.first) * count_b + (seed_k - eb.first);
  int best_order = seed_order;
  for (int i = ea.first; i < ea.first + ea.count; ++i) {
    const Bound& bi = bounds_W_[static_cast<size_t>(i)];
    for (int k = eb.first; k < eb.first + eb.count; ++k) {
      const int o = (i - ea.first) * count_b + (k - eb.first);
      if (o == seed_order || !BoundBelow(bi, bounds_W_[static_cast<size_t>(k)], best.distance)) continue;
      const SignedDistance d = distance(i, k);
      if (d.distance < best.distance || (d.distance == best.distance && o < best_order)) {
        take(d);
        best_order = o;
      }
    }
  }
  return best;
}

void CollisionWorld::AddNearPrimitives(const SegmentDistance& closest, double threshold,
                                       CollisionReport& report) const {
  const Entry& ea = segments_[static_cast<size_t>(closest.segment_a)];
  const Entry& eb = segments_[static_cast<size_t>(closest.segment_b)];
  if (ea.count == 1 && eb.count == 1) return;
  for (int i = ea.first; i < ea.first + ea.count; ++i) {
    const Bound& bi = bounds_W_[static_cast<size_t>(i)];
    for (int k = eb.first; k < eb.first + eb.count; ++k) {
      const Bound& bk = bounds_W_[static_cast<size_t>(k)];
      if (!BoundBelow(bi, bk, threshold)) continue;
      const SignedDistance d =
          PrimitiveDistance(primitives_W_[static_cast<size_t>(i)], primitives_W_[static_cast<size_t>(k)]);
      if (!(d.distance < threshold) || (d.p_A == closest.p_WA && d.p_B == closest.p_WB)) continue;
      if (report.num_near_primitives_ >= static_cast<int>(report.near_primitives_.size())) {
        report.truncated = true;
        return;
      }
      SegmentDistance& out = report.near_primitives_[static_cast<size_t>(report.num_near_primitives_++)];
      out = closest;
      out.distance = d.distance;
      out.p_WA = d.p_A;
      out.p_WB = d.p_B;
      out.nhat_BA_W = d.nhat_BA;
    }
  }
}

void CollisionWorld::Evaluate(std::span<const SegmentPair> pairs, double threshold,
                              CollisionReport& report, double primitive_threshold) const {
  report.num_evaluated = 0;
  report.num_near_ = 0;
  report.num_near_primitives_ = 0;
  report.truncated = false;
  report.closest = SegmentDistance{};
  report.closest.distance = std::numeric_limits<double>::infinity();
  // Broad phase: each pair's lower bound from the segments' spheres and boxes. Pass 1
  // evaluates, in list order, the pairs that may be closer than either threshold: near() and
  // near_primitives() are exact. Pass 2 finds the closest pair exactly among the rest, skipping
  // a pair whose bound is no less than the best distance so far; when pass 1 found a pair
  // closer than the cut, every other pair's bound is above it and pass 2 has nothing to do.
  const double cut = std::max(threshold, primitive_threshold);
  size_t closest_index = 0;  // list order breaks ties between equal distances, as one pass would
  for (size_t i = 0; i < pairs.size(); ++i) {
    const SegmentPair& pair = pairs[i];
    const Entry& ea = segments_[static_cast<size_t>(pair.a)];
    const Entry& eb = segments_[static_cast<size_t>(pair.b)];
    if (!ea.enabled || !eb.enabled) continue;
    ++report.num_evaluated;
    if (!BoundBelow(ea.bound_W, eb.bound_W, cut)) continue;
    const SegmentDistance d = Distance(pair.a, pair.b);
    if (d.distance < report.closest.distance) {
      report.closest = d;
      closest_index = i;
    }
    if (d.distance < threshold) {
      if (report.num_near_ < report.capacity()) {
        report.near_[static_cast<size_t>(report.num_near_++)] = d;
      } else {
        report.truncated = true;
      }
    }
    if (d.distance < primitive_threshold) AddNearPrimitives(d, primitive_threshold, report);
  }
  if (report.closest.distance < cut) return;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const SegmentPair& pair = pairs[i];
    const Entry& ea = segments_[static_cast<size_t>(pair.a)];
    const Entry& eb = segments_[static_cast<size_t>(pair.b)];
    const double best = report.closest.distance;
    if (!ea.enabled || !eb.enabled || BoundBelow(ea.bound_W, eb.bound_W, cut) ||
        !BoundBelow(ea.bound_W, eb.bound_W, best)) {
      continue;
    }
    const SegmentDistance d = Distance(pair.a, pair.b);
    if (d.distance < best || (d.distance == best && i < closest_index)) {
      report.closest = d;
      closest_index = i;
    }
  }
}

}  // namespace pointguard::control
