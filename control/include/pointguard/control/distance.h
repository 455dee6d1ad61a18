#pragma once
// Signed distance between spheres and capsules (sphere-swept line segments), the primitives
// the collision model is built from (paper Sec. II, Fig. 1).
//
// Pure functions, no allocation, no exceptions. Every input with finite coordinates and
// non-negative radii gives a finite distance and a unit normal, including the degenerate
// cases: parallel and anti-parallel axes, zero-length capsules, intersecting axes and
// coincident centres.

#include <Eigen/Core>

namespace pointguard::control {

// All points within `radius` of `center`.
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m
  double radius = 0.0;                                // m, >= 0
};

// All points within `radius` of the segment from `a` to `b` (a sphere-swept line). A capsule
// with a == b is a sphere.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m, one end of the axis
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // m, the other end
  double radius = 0.0;                          // m, >= 0
};

// The signed distance between shapes A and B, with witness points on both surfaces.
// Invariant: p_A - p_B = distance * nhat_BA, |nhat_BA| = 1.
// - distance > 0: separated; p_A, p_B are the closest points and nhat_BA points from B to A.
// - distance < 0: overlapping by -distance; nhat_BA is still the direction in which moving A
//   increases the distance (it points from B's core to A's core), and p_A, p_B are the
//   surface points of each shape deepest along it (p_A = c_A - r_A nhat_BA and
//   p_B = c_B + r_B nhat_BA for the closest core points c_A, c_B).
// When the closest points are not unique (parallel overlapping axes) the witnesses are the
// midpoint of the set of closest points, which keeps them symmetric.
// Symmetry: Distance(B, A) gives the same distance, the witness points swapped and the normal
// negated, bit for bit (except for identical shapes, whose normal cannot be negated).
struct SignedDistance {
  double distance = 0.0;                         // m
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();  // m, witness point on A
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();  // m, witness point on B
  Eigen::Vector3d nhat_BA = Eigen::Vector3d::UnitZ();
};

SignedDistance SphereSphereDistance(const Sphere& A, const Sphere& B);
SignedDistance SphereCapsuleDistance(const Sphere& A, const Capsule& B);
SignedDistance CapsuleSphereDistance(const Capsule& A, const Sphere& B);
SignedDistance CapsuleCapsuleDistance(const Capsule& A, const Capsule& B);

// One primitive of a collision segment: a sphere (uses `a` as its centre) or a capsule.
struct Primitive {
  enum class Kind { kSphere, kCapsule };
  Kind kind = Kind::kSphere;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m, sphere centre or capsule end
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // m, capsule end (equal to a for a sphere)
  double radius = 0.0;                          // m

  static Primitive MakeSphere(const Sphere& s) { return {Kind::kSphere, s.center, s.center, s.radius}; }
  static Primitive MakeCapsule(const Capsule& c) { return {Kind::kCapsule, c.a, c.b, c.radius}; }
  Sphere AsSphere() const { return {a, radius}; }
  Capsule AsCapsule() const { return {a, b, radius}; }
};

// Dispatches on the two kinds; same invariant as above.
SignedDistance PrimitiveDistance(const Primitive& A, const Primitive& B);

// A rotation taking +z onto the direction of `axis`: the frame of a capsule or cylinder in
// the convention of URDF, FCL and RViz markers, whose cylinders run along z. Exact for every
// direction; the identity for a zero axis. Which of the rotations about the axis it returns
// is unspecified (a cylinder does not show it).
Eigen::Matrix3d RotationFromZ(const Eigen::Vector3d& axis);

// The closest points of segments [a1, b1] and [a2, b2]: c1 = a1 + s (b1 - a1),
// c2 = a2 + t (b2 - a2), s, t in [0, 1]. For parallel segments whose projections overlap,
// (s, t) is the midpoint of the overlap, so the result is symmetric in the two segments.
struct SegmentClosestPoints {
  double s = 0.0;
  double t = 0.0;
  Eigen::Vector3d c1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d c2 = Eigen::Vector3d::Zero();
};
SegmentClosestPoints ClosestPointsOnSegments(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                             const Eigen::Vector3d& a2, const Eigen::Vector3d& b2);

}  // namespace pointguard::control
