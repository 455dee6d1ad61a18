// Properties of the sphere/capsule signed distances: the invariant, symmetry, and a defined
// normal in every degenerate case (parallel, anti-parallel, zero-length, intersecting axes,
// coincident centres).
#include "pointguard/control/distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

// The header's contract: finite, unit normal, p_A - p_B = distance * nhat_BA.
void ExpectWellFormed(const SignedDistance& r, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(std::isfinite(r.distance)) << "distance must be finite";
  ASSERT_TRUE(r.p_A.allFinite() && r.p_B.allFinite() && r.nhat_BA.allFinite()) << "witnesses and normal must be finite";
  EXPECT_NEAR(r.nhat_BA.norm(), 1.0, 1e-12) << "the normal must be a unit vector";
  EXPECT_LT((r.p_A - r.p_B - r.distance * r.nhat_BA).norm(), 1e-12) << "p_A - p_B must equal distance * nhat_BA";
}

// d(A, B) and d(B, A) agree exactly, with swapped witnesses and a negated normal.
void ExpectSymmetric(const SignedDistance& ab, const SignedDistance& ba) {
  EXPECT_EQ(ab.distance, ba.distance) << "d(A,B) must equal d(B,A)";
  EXPECT_EQ(ab.p_A, ba.p_B) << "the witness on A must not depend on the argument order";
  EXPECT_EQ(ab.p_B, ba.p_A) << "the witness on B must not depend on the argument order";
  EXPECT_EQ(ab.nhat_BA, Vector3d(-ba.nhat_BA)) << "swapping the arguments must negate the normal";
}

void ExpectCapsulePairWellFormedAndSymmetric(const Capsule& A, const Capsule& B, const char* what) {
  const SignedDistance ab = CapsuleCapsuleDistance(A, B);
  const SignedDistance ba = CapsuleCapsuleDistance(B, A);
  ExpectWellFormed(ab, what);
  ExpectWellFormed(ba, what);
  SCOPED_TRACE(what);
  ExpectSymmetric(ab, ba);
}

TEST(Distance, SeparatedSpheresGiveGapAlongCentreLine) {
  const SignedDistance r = SphereSphereDistance({{0, 0, 0}, 0.1}, {{1, 0, 0}, 0.2});
  ExpectWellFormed(r, "spheres");
  EXPECT_DOUBLE_EQ(r.distance, 0.7);
  EXPECT_TRUE(r.nhat_BA.isApprox(Vector3d(-1, 0, 0))) << "nhat_BA must point from B to A";
  EXPECT_TRUE(r.p_A.isApprox(Vector3d(0.1, 0, 0)));
  EXPECT_TRUE(r.p_B.isApprox(Vector3d(0.8, 0, 0)));
}

TEST(Distance, OverlappingSpheresGiveNegativeDistanceAndDeepestPoints) {
  const SignedDistance r = SphereSphereDistance({{0, 0, 0}, 0.3}, {{0.5, 0, 0}, 0.3});
  ExpectWellFormed(r, "overlap");
  EXPECT_DOUBLE_EQ(r.distance, -0.1);
  EXPECT_TRUE(r.nhat_BA.isApprox(Vector3d(-1, 0, 0))) << "the normal must still point from B's centre to A's";
  EXPECT_TRUE(r.p_A.isApprox(Vector3d(0.3, 0, 0))) << "p_A is A's deepest point into B";
  EXPECT_TRUE(r.p_B.isApprox(Vector3d(0.2, 0, 0))) << "p_B is B's deepest point into A";
}

TEST(Distance, CoincidentSphereCentresHaveDefinedAntisymmetricNormal) {
  const Sphere A{{0.1, 0.2, 0.3}, 0.1};
  const Sphere B{{0.1, 0.2, 0.3}, 0.2};
  const SignedDistance ab = SphereSphereDistance(A, B);
  const SignedDistance ba = SphereSphereDistance(B, A);
  ExpectWellFormed(ab, "coincident");
  ExpectWellFormed(ba, "coincident");
  EXPECT_DOUBLE_EQ(ab.distance, -0.3);
  ExpectSymmetric(ab, ba);
}

TEST(Distance, IdenticalShapesHaveFiniteUnitNormal) {
  const Sphere s{{0.1, 0.2, 0.3}, 0.1};
  ExpectWellFormed(SphereSphereDistance(s, s), "identical spheres");
  const Capsule c{{0, 0, 0}, {0, 0, 1}, 0.1};
  const SignedDistance r = CapsuleCapsuleDistance(c, c);
  ExpectWellFormed(r, "identical capsules");
  EXPECT_DOUBLE_EQ(r.distance, -0.2);
  EXPECT_NEAR(r.nhat_BA.z(), 0.0, 1e-15) << "the normal must leave the shared axis perpendicularly";
}

TEST(Distance, SphereCentreOnCapsuleAxisLeavesPerpendicularly) {
  const Sphere s{{0, 0, 0.5}, 0.05};
  const Capsule c{{0, 0, 0}, {0, 0, 1}, 0.1};
  const SignedDistance r = SphereCapsuleDistance(s, c);
  ExpectWellFormed(r, "sphere on axis");
  EXPECT_DOUBLE_EQ(r.distance, -0.15);
  EXPECT_NEAR(r.nhat_BA.dot(Vector3d::UnitZ()), 0.0, 1e-15) << "normal must be perpendicular to the axis";
  const SignedDistance flipped = SphereCapsuleDistance(s, {c.b, c.a, c.radius});
  EXPECT_TRUE(flipped.nhat_BA.isApprox(r.nhat_BA)) << "the normal must not depend on the order of the capsule's ends";
  ExpectSymmetric(r, CapsuleSphereDistance(c, s));
}

TEST(Distance, SphereBeyondCapsuleEndUsesTheEndCap) {
  const SignedDistance r = SphereCapsuleDistance({{0, 0, 2}, 0.1}, {{0, 0, 0}, {0, 0, 1}, 0.2});
  ExpectWellFormed(r, "end cap");
  EXPECT_DOUBLE_EQ(r.distance, 0.7);
  EXPECT_TRUE(r.p_B.isApprox(Vector3d(0, 0, 1.2)));
}

TEST(Distance, CrossingCapsulesAreSeparatedAlongTheCommonPerpendicular) {
  const Capsule A{{-1, 0, 0.5}, {1, 0, 0.5}, 0.1};
  const Capsule B{{0, -1, 0}, {0, 1, 0}, 0.2};
  const SignedDistance r = CapsuleCapsuleDistance(A, B);
  ExpectWellFormed(r, "crossing");
  EXPECT_DOUBLE_EQ(r.distance, 0.2);
  EXPECT_TRUE(r.p_A.isApprox(Vector3d(0, 0, 0.4)));
  EXPECT_TRUE(r.p_B.isApprox(Vector3d(0, 0, 0.2)));
}

TEST(Distance, IntersectingAxesHaveNormalAlongTheCrossProduct) {
  const Capsule A{{-1, 0, 0}, {1, 0, 0}, 0.1};
  const Capsule B{{0, -1, 0}, {0, 1, 0}, 0.1};
  ExpectCapsulePairWellFormedAndSymmetric(A, B, "intersecting axes");
  const SignedDistance r = CapsuleCapsuleDistance(A, B);
  EXPECT_DOUBLE_EQ(r.distance, -0.2);
  EXPECT_NEAR(std::abs(r.nhat_BA.z()), 1.0, 1e-15) << "the normal must be perpendicular to both axes";
}

TEST(Distance, ParallelCapsulesHaveSymmetricWitnessPoints) {
  const Capsule A{{0, 0, 0}, {0, 0, 1}, 0.1};
  const Capsule B{{0.5, 0, 0.4}, {0.5, 0, 2.0}, 0.1};
  ExpectCapsulePairWellFormedAndSymmetric(A, B, "parallel");
  const SignedDistance r = CapsuleCapsuleDistance(A, B);
  EXPECT_DOUBLE_EQ(r.distance, 0.3);
  // The closest points form the overlap z in [0.4, 1]; the witnesses sit at its middle.
  EXPECT_TRUE(r.p_A.isApprox(Vector3d(0.1, 0, 0.7))) << r.p_A.transpose();
  EXPECT_TRUE(r.p_B.isApprox(Vector3d(0.4, 0, 0.7))) << r.p_B.transpose();
}

TEST(Distance, AntiParallelCapsulesMatchParallelOnes) {
  const Capsule A{{0, 0, 0}, {0, 0, 1}, 0.1};
  const Capsule B{{0.5, 0, 0.4}, {0.5, 0, 2.0}, 0.1};
  const Capsule B_reversed{B.b, B.a, B.radius};
  ExpectCapsulePairWellFormedAndSymmetric(A, B_reversed, "anti-parallel");
  const SignedDistance r = CapsuleCapsuleDistance(A, B);
  const SignedDistance reversed = CapsuleCapsuleDistance(A, B_reversed);
  EXPECT_NEAR(reversed.distance, r.distance, 1e-15);
  EXPECT_TRUE(reversed.p_A.isApprox(r.p_A, 1e-14)) << "reversing an axis must not move the witnesses";
  EXPECT_TRUE(reversed.p_B.isApprox(r.p_B, 1e-14));
}

TEST(Distance, ParallelCapsulesWithDisjointProjectionsUseTheNearEnds) {
  const Capsule A{{0, 0, 0}, {0, 0, 1}, 0.1};
  const Capsule B{{0.3, 0, 1.4}, {0.3, 0, 2.0}, 0.1};
  ExpectCapsulePairWellFormedAndSymmetric(A, B, "parallel, disjoint");
  const SignedDistance r = CapsuleCapsuleDistance(A, B);
  EXPECT_DOUBLE_EQ(r.distance, 0.5 - 0.2);
}

TEST(Distance, CollinearOverlappingCapsulesHaveDefinedNormal) {
  const Capsule A{{0, 0, 0}, {0, 0, 1}, 0.1};
  const Capsule B{{0, 0, 0.5}, {0, 0, 2}, 0.05};
  ExpectCapsulePairWellFormedAndSymmetric(A, B, "collinear");
  const SignedDistance r = CapsuleCapsuleDistance(A, B);
  EXPECT_DOUBLE_EQ(r.distance, -0.15);
  EXPECT_NEAR(r.nhat_BA.z(), 0.0, 1e-15) << "the normal must leave the common axis perpendicularly";
}

TEST(Distance, ZeroLengthCapsulesBehaveAsSpheres) {
  const Capsule point_capsule{{0.2, 0.1, 0.3}, {0.2, 0.1, 0.3}, 0.05};
  const Capsule other{{0, 0, 0}, {0, 0, 1}, 0.1};
  ExpectCapsulePairWellFormedAndSymmetric(point_capsule, other, "zero-length vs capsule");
  const SignedDistance as_capsule = CapsuleCapsuleDistance(point_capsule, other);
  const SignedDistance as_sphere = SphereCapsuleDistance({point_capsule.a, point_capsule.radius}, other);
  EXPECT_NEAR(as_capsule.distance, as_sphere.distance, 1e-15);
  EXPECT_TRUE(as_capsule.p_A.isApprox(as_sphere.p_A, 1e-14));
  ExpectCapsulePairWellFormedAndSymmetric(point_capsule, {{0.2, 0.1, 0.3}, {0.2, 0.1, 0.3}, 0.1},
                                          "two coincident zero-length capsules");
  ExpectCapsulePairWellFormedAndSymmetric(point_capsule, {{0.2, 0.1, 0.0}, {0.2, 0.1, 0.6}, 0.1},
                                          "zero-length on the other's axis");
}

TEST(Distance, RandomPairsAreWellFormedAndSymmetric) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-0.5, 0.5);
  std::uniform_real_distribution<double> radius(0.0, 0.2);
  auto point = [&] { return Vector3d(coordinate(rng), coordinate(rng), coordinate(rng)); };
  for (int i = 0; i < 20000; ++i) {
    const Capsule A{point(), point(), radius(rng)};
    const Capsule B{point(), point(), radius(rng)};
    const SignedDistance ab = CapsuleCapsuleDistance(A, B);
    ExpectWellFormed(ab, "random capsules");
    ExpectSymmetric(ab, CapsuleCapsuleDistance(B, A));
    const Sphere S{point(), radius(rng)};
    const SignedDistance sc = SphereCapsuleDistance(S, B);
    ExpectWellFormed(sc, "random sphere-capsule");
    ExpectSymmetric(sc, CapsuleSphereDistance(B, S));
    if (HasFailure()) break;
  }
}

TEST(Distance, PrimitiveDistanceDispatchesOnKinds) {
  const Sphere s{{0, 0, 2}, 0.1};
  const Capsule c{{0, 0, 0}, {0, 0, 1}, 0.2};
  EXPECT_EQ(PrimitiveDistance(Primitive::MakeSphere(s), Primitive::MakeCapsule(c)).distance,
            SphereCapsuleDistance(s, c).distance);
  EXPECT_EQ(PrimitiveDistance(Primitive::MakeCapsule(c), Primitive::MakeSphere(s)).distance,
            CapsuleSphereDistance(c, s).distance);
  EXPECT_EQ(PrimitiveDistance(Primitive::MakeSphere(s), Primitive::MakeSphere(s)).distance, -0.2);
  EXPECT_EQ(PrimitiveDistance(Primitive::MakeCapsule(c), Primitive::MakeCapsule(c)).distance, -0.4);
}

// Every direction, the poles, the equator and the directions beside -z included: a proper
// rotation (R^T R = I, det R = 1) that takes z onto the axis.
TEST(RotationFromZ, IsAProperRotationTakingZOntoEveryAxis) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Vector3d> axes = {Vector3d::UnitZ(), -Vector3d::UnitZ(), Vector3d::UnitX(), -Vector3d::UnitY(),
                                Vector3d(1e-9, 0.0, -1.0), Vector3d(0.0, -1e-12, -1.0), Vector3d(1.0, 1.0, -1e-15),
                                3.0 * Vector3d(0.2, -0.4, 0.9)};
  for (int i = 0; i < 1000; ++i) axes.emplace_back(normal(rng), normal(rng), normal(rng));
  for (const Vector3d& axis : axes) {
    const Eigen::Matrix3d R = RotationFromZ(axis);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14) << axis.transpose();
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14) << axis.transpose();
    EXPECT_LT((R.col(2) - axis.normalized()).norm(), 1e-15 * 4) << axis.transpose();
  }
  EXPECT_EQ(RotationFromZ(Vector3d::Zero()), Eigen::Matrix3d::Identity());
  EXPECT_EQ(RotationFromZ(Vector3d::UnitZ()), Eigen::Matrix3d::Identity());
}

}  // namespace
}  // namespace pointguard::control
