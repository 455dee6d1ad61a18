#include "pointguard/control/distance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

// Core points closer than this are treated as coincident: the direction between them is
// rounding noise, so a geometric fallback normal is used instead (1e-12 m, far below any
// radius of the model).
constexpr double kCoincident = 1e-12;
// A segment shorter than this (1e-12 m) is a point.
constexpr double kZeroLengthSquared = 1e-24;
// Segments with sin^2 of their angle below this are treated as parallel: the general
// formula divides by it. Between exact and detected parallelism the distance varies by at
// most length * angle, and the parallel branch picks the best of three candidates.
constexpr double kParallelSin2 = 1e-12;

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

// A unit vector perpendicular to u (non-zero) that depends only on the line of u, not on its
// sign, so that a capsule's fallback normal does not depend on the order of its ends.
Vector3d CanonicalPerpendicular(Vector3d u) {
  Eigen::Index largest = 0;
  u.cwiseAbs().maxCoeff(&largest);
  if (u[largest] < 0.0) u = -u;
  Eigen::Index smallest = 0;
  u.cwiseAbs().minCoeff(&smallest);
  return u.cross(Vector3d::Unit(smallest)).normalized();
}

// Lexicographic order on (a, b, radius): a strict weak order used to evaluate every
// symmetric pair in one canonical argument order, which makes d(A, B) = d(B, A) exact.
bool LexLess(const Vector3d& a1, const Vector3d& b1, double r1, const Vector3d& a2,
             const Vector3d& b2, double r2) {
  for (int i = 0; i < 3; ++i) {
    if (a1[i] != a2[i]) return a1[i] < a2[i];
  }
  for (int i = 0; i < 3; ++i) {
    if (b1[i] != b2[i]) return b1[i] < b2[i];
  }
  return r1 < r2;
}

SignedDistance Swapped(const SignedDistance& r) { return {r.distance, r.p_B, r.p_A, -r.nhat_BA}; }

// The result for two radius-inflated core points cA (on A's axis) and cB (on B's axis).
SignedDistance FromCorePoints(const Vector3d& cA, double rA, const Vector3d& cB, double rB,
                              const Vector3d& fallback_nhat_BA) {
  const Vector3d delta = cA - cB;
  const double core_distance = delta.norm();
  SignedDistance r;
  r.nhat_BA = core_distance > kCoincident ? Vector3d(delta / core_distance) : fallback_nhat_BA;
  r.distance = core_distance - rA - rB;
  r.p_A = cA - rA * r.nhat_BA;
  // Written through the invariant so that it holds exactly in the coincident case too.
  r.p_B = r.p_A - r.distance * r.nhat_BA;
  return r;
}

Vector3d ClosestPointOnSegment(const Vector3d& a, const Vector3d& b, const Vector3d& p) {
  const Vector3d d = b - a;
  const double length_squared = d.squaredNorm();
  if (length_squared <= kZeroLengthSquared) return a;
  return a + Clamp01(d.dot(p - a) / length_squared) * d;
}

SignedDistance CapsuleCapsuleOrdered(const Capsule& A, const Capsule& B) {
  const SegmentClosestPoints cp = ClosestPointsOnSegments(A.a, A.b, B.a, B.b);
  Vector3d fallback = Vector3d::UnitZ();
  const Vector3d uA = A.b - A.a;
  const Vector3d uB = B.b - B.a;
  if ((cp.c1 - cp.c2).norm() <= kCoincident) {
    // Intersecting axes: the common perpendicular separates them fastest.
    const Vector3d cross = uA.cross(uB);
    if (cross.squaredNorm() > kParallelSin2 * uA.squaredNorm() * uB.squaredNorm() &&
        cross.squaredNorm() > 0.0) {
      fallback = cross.normalized();
    } else if (uA.squaredNorm() > kZeroLengthSquared) {
      fallback = CanonicalPerpendicular(uA);
    } else if (uB.squaredNorm() > kZeroLengthSquared) {
      fallback = CanonicalPerpendicular(uB);
    }
  }
  return FromCorePoints(cp.c1, A.radius, cp.c2, B.radius, fallback);
}

}  // namespace

SegmentClosestPoints ClosestPointsOnSegments(const Vector3d& a1, const Vector3d& b1,
                                             const Vector3d& a2, const Vector3d& b2) {
  const Vector3d d1 = b1 - a1;
  const Vector3d d2 = b2 - a2;
  const Vector3d r = a1 - a2;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  SegmentClosestPoints out;
  double& s = out.s;
  double& t = out.t;
  if (a <= kZeroLengthSquared && e <= kZeroLengthSquared) {
    s = t = 0.0;
  } else if (a <= kZeroLengthSquared) {
    s = 0.0;
    t = Clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kZeroLengthSquared) {
      t = 0.0;
      s = Clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denom = std::max(0.0, a * e - b * b);  // = a e sin^2(angle)
      // t of the point of segment 2 closest to c1(s), and back: each is a clamped projection.
      auto t_of = [&](double s_value) { return Clamp01((b * s_value + f) / e); };
      auto s_of = [&](double t_value) { return Clamp01((b * t_value - c) / a); };
      if (denom > kParallelSin2 * a * e) {
        s = Clamp01((b * f - c * e) / denom);
        t = (b * s + f) / e;
        if (t < 0.0) {
          t = 0.0;
          s = s_of(0.0);
        } else if (t > 1.0) {
          t = 1.0;
          s = s_of(1.0);
        }
      } else {
        // Parallel: segment 2's ends project onto line 1 at s0, s1. Where the projections
        // overlap, every s in the overlap is (nearly) optimal; take its midpoint unless an
        // end of the overlap is measurably closer (nearly parallel segments).
        const double s0 = -c / a;
        const double s1 = (b - c) / a;
        const double lo = std::max(0.0, std::min(s0, s1));
        const double hi = std::min(1.0, std::max(s0, s1));
        auto squared_gap = [&](double s_value, double t_value) {
          return (r + s_value * d1 - t_value * d2).squaredNorm();
        };
        if (lo <= hi) {
          s = 0.5 * (lo + hi);
          t = t_of(s);
          double best = squared_gap(s, t);
          for (const double candidate : {lo, hi}) {
            const double t_candidate = t_of(candidate);
            const double s_candidate = s_of(t_candidate);
            const double gap = squared_gap(s_candidate, t_candidate);
            if (gap < best * (1.0 - 1e-12)) {
              best = gap;
              s = s_candidate;
              t = t_candidate;
            }
          }
        } else {
          s = std::min(s0, s1) > 1.0 ? 1.0 : 0.0;
          t = t_of(s);
          s = s_of(t);
        }
      }
    }
  }
  out.c1 = a1 + s * d1;
  out.c2 = a2 + t * d2;
  return out;
}

SignedDistance SphereSphereDistance(const Sphere& A, const Sphere& B) {
  if (LexLess(B.center, B.center, B.radius, A.center, A.center, A.radius)) {
    return Swapped(SphereSphereDistance(B, A));
  }
  // Coincident centres: any direction separates them equally; +z, negated when swapped.
  return FromCorePoints(A.center, A.radius, B.center, B.radius, Vector3d::UnitZ());
}

SignedDistance SphereCapsuleDistance(const Sphere& A, const Capsule& B) {
  const Vector3d cB = ClosestPointOnSegment(B.a, B.b, A.center);
  const Vector3d uB = B.b - B.a;
  // Centre on the axis: leave the axis perpendicularly.
  const Vector3d fallback =
      uB.squaredNorm() > kZeroLengthSquared ? CanonicalPerpendicular(uB) : Vector3d::UnitZ();
  return FromCorePoints(A.center, A.radius, cB, B.radius, fallback);
}

SignedDistance CapsuleSphereDistance(const Capsule& A, const Sphere& B) {
  return Swapped(SphereCapsuleDistance(B, A));
}

SignedDistance CapsuleCapsuleDistance(const Capsule& A, const Capsule& B) {
  if (LexLess(B.a, B.b, B.radius, A.a, A.b, A.radius)) {
    return Swapped(CapsuleCapsuleOrdered(B, A));
  }
  return CapsuleCapsuleOrdered(A, B);
}

SignedDistance PrimitiveDistance(const Primitive& A, const Primitive& B) {
  using Kind = Primitive::Kind;
  if (A.kind == Kind::kSphere) {
    return B.kind == Kind::kSphere ? SphereSphereDistance(A.AsSphere(), B.AsSphere())
                                   : SphereCapsuleDistance(A.AsSphere(), B.AsCapsule());
  }
  return B.kind == Kind::kSphere ? CapsuleSphereDistance(A.AsCapsule(), B.AsSphere())
                                 : CapsuleCapsuleDistance(A.AsCapsule(), B.AsCapsule());
}

Eigen::Matrix3d RotationFromZ(const Vector3d& axis) {
  const double length = axis.norm();
  if (!(length > 0.0)) return Eigen::Matrix3d::Identity();
  Vector3d u = axis / length;
  // Rodrigues from z to u: R = I + K + K^2 / (1 + u_z), K the cross-product matrix of z x u.
  // For the lower hemisphere, flip u into the upper one first (a half turn about x), so that
  // 1 + u_z never cancels.
  const bool lower = u.z() < 0.0;
  if (lower) u = Vector3d(u.x(), -u.y(), -u.z());
  Eigen::Matrix3d K;
  K << 0.0, 0.0, u.x(),  //
      0.0, 0.0, u.y(),   //
      -u.x(), -u.y(), 0.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity() + K + (K * K) / (1.0 + u.z());
  if (lower) R = Vector3d(1.0, -1.0, -1.0).asDiagonal() * R;
  return R;
}

}  // namespace pointguard::control
