// Differential test of the capsule and sphere-capsule distances against FCL 0.7 on random
// pairs, overlapping ones included. FCL runs with enable_signed_distance = false: with it on,
// FCL 0.7 sends capsules to its slow, inexact GJK path instead of the analytic one.
#include <gtest/gtest.h>

#include <random>

#include "pointguard/control/distance.h"

#ifdef POINTGUARD_HAVE_FCL
#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#endif

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

#ifdef POINTGUARD_HAVE_FCL

// FCL's capsule is centred at the origin of its frame with its axis along z.
fcl::Transform3d CapsuleFrame(const Capsule& c) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = 0.5 * (c.a + c.b);
  X.linear() = RotationFromZ(c.b - c.a);
  return X;
}

struct FclResult {
  double distance;
  Vector3d p1, p2;
};

FclResult FclDistance(const fcl::CollisionGeometryd& g1, const fcl::Transform3d& X1,
                      const fcl::CollisionGeometryd& g2, const fcl::Transform3d& X2) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.enable_signed_distance = false;
  fcl::DistanceResultd result;
  fcl::distance(&g1, X1, &g2, X2, request, result);
  return {result.min_distance, result.nearest_points[0], result.nearest_points[1]};
}

// Random shapes in a 1 m box with radii up to 0.12 m: about 5 % (sphere-capsule) to 15 % (capsule-capsule) of the pairs overlap.
class RandomShapes {
 public:
  explicit RandomShapes(uint64_t seed) : rng_(seed) {}
  Vector3d Point() { return {coordinate_(rng_), coordinate_(rng_), coordinate_(rng_)}; }
  double Radius() { return radius_(rng_); }
  Capsule NextCapsule() {
    const Vector3d a = Point();
    return {a, Point(), Radius()};
  }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> coordinate_{-0.5, 0.5};
  std::uniform_real_distribution<double> radius_{0.005, 0.12};
};

// Our own checks where FCL is no reference (overlap): the invariant holds, and each witness
// lies on its own shape's surface, so that -distance is a true penetration along nhat_BA.
void ExpectOverlapWitnessesOnSurfaces(const SignedDistance& r, const Capsule& A, const Capsule& B) {
  EXPECT_LT((r.p_A - r.p_B - r.distance * r.nhat_BA).norm(), 1e-12) << "p_A - p_B must equal distance * nhat_BA";
  EXPECT_NEAR(SphereCapsuleDistance({r.p_A, 0.0}, A).distance, 0.0, 1e-12) << "p_A must lie on A's surface";
  EXPECT_NEAR(SphereCapsuleDistance({r.p_B, 0.0}, B).distance, 0.0, 1e-12) << "p_B must lie on B's surface";
}

constexpr int kPairs = 100000;

TEST(DistanceFcl, CapsuleCapsuleMatchesFcl) {
  RandomShapes shapes(2024);
  int separated = 0, overlapping = 0, witnesses_compared = 0;
  for (int i = 0; i < kPairs && !HasFailure(); ++i) {
    const Capsule A = shapes.NextCapsule();
    const Capsule B = shapes.NextCapsule();
    const SignedDistance ours = CapsuleCapsuleDistance(A, B);
    const fcl::Capsuled fa(A.radius, (A.b - A.a).norm());
    const fcl::Capsuled fb(B.radius, (B.b - B.a).norm());
    const FclResult theirs = FclDistance(fa, CapsuleFrame(A), fb, CapsuleFrame(B));
    SCOPED_TRACE("pair " + std::to_string(i));
    // The core segments' distance decides overlap; FCL's analytic path returns it signed.
    EXPECT_EQ(ours.distance < 0.0, theirs.distance < 0.0) << "overlap must agree with FCL";
    if (ours.distance > 0.0) {
      ++separated;
      EXPECT_NEAR(ours.distance, theirs.distance, 1e-9);
      // The closest points are unique unless the axes are (nearly) parallel.
      const Vector3d uA = (A.b - A.a).normalized();
      const Vector3d uB = (B.b - B.a).normalized();
      if (uA.cross(uB).norm() > 1e-2) {
        ++witnesses_compared;
        EXPECT_LT((ours.p_A - theirs.p1).norm(), 1e-7) << "witness on A differs from FCL's";
        EXPECT_LT((ours.p_B - theirs.p2).norm(), 1e-7) << "witness on B differs from FCL's";
      }
    } else {
      ++overlapping;
      ExpectOverlapWitnessesOnSurfaces(ours, A, B);
    }
  }
  EXPECT_GT(separated, kPairs / 4) << "the sample must exercise separated pairs";
  EXPECT_GT(overlapping, kPairs / 50) << "the sample must exercise overlapping pairs";
  EXPECT_GT(witnesses_compared, separated * 9 / 10);
}

TEST(DistanceFcl, SphereCapsuleMatchesFcl) {
  RandomShapes shapes(4711);
  int separated = 0, overlapping = 0;
  for (int i = 0; i < kPairs && !HasFailure(); ++i) {
    const Sphere S{shapes.Point(), shapes.Radius()};
    const Capsule B = shapes.NextCapsule();
    const SignedDistance ours = SphereCapsuleDistance(S, B);
    fcl::Transform3d X_S = fcl::Transform3d::Identity();
    X_S.translation() = S.center;
    const fcl::Sphered fs(S.radius);
    const fcl::Capsuled fb(B.radius, (B.b - B.a).norm());
    const FclResult theirs = FclDistance(fs, X_S, fb, CapsuleFrame(B));
    SCOPED_TRACE("pair " + std::to_string(i));
    EXPECT_EQ(ours.distance < 0.0, theirs.distance < 0.0) << "overlap must agree with FCL";
    if (ours.distance > 0.0) {
      ++separated;
      EXPECT_NEAR(ours.distance, theirs.distance, 1e-9);
      EXPECT_LT((ours.p_A - theirs.p1).norm(), 1e-7) << "witness on the sphere differs from FCL's";
      EXPECT_LT((ours.p_B - theirs.p2).norm(), 1e-7) << "witness on the capsule differs from FCL's";
    } else {
      ++overlapping;
      ExpectOverlapWitnessesOnSurfaces(ours, {S.center, S.center, S.radius}, B);
    }
  }
  EXPECT_GT(separated, kPairs / 4) << "the sample must exercise separated pairs";
  EXPECT_GT(overlapping, kPairs / 50) << "the sample must exercise overlapping pairs";
}

#else
TEST(DistanceFcl, RequiresFcl) { GTEST_SKIP() << "FCL (libfcl-dev) not found at configure time"; }
#endif

}  // namespace
}  // namespace pointguard::control
