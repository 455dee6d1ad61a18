// The collision world: segment distance is the minimum over primitives, the report holds the
// closest pair and exactly the pairs below the threshold, and segments can be added, moved,
// re-attached and switched off.
#include "pointguard/control/collision_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "humanoid_fixture.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
using testing::Humanoid;
using testing::RandomConfiguration;

struct Posed {
  explicit Posed(const RobotModel& model) : ws(model), world(model) {}
  void Pose(const RobotModel& model, const VectorXd& q) {
    ForwardKinematics(model, q, ws);
    world.UpdatePoses(ws);
  }
  KinematicsWorkspace ws;
  CollisionWorld world;
};

TEST(CollisionWorld, RestConfigurationIsInTheGreenZone) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  posed.Pose(model, model.rest_configuration());
  for (const SegmentPair& pair : posed.world.pairs()) {
    EXPECT_GT(posed.world.Distance(pair.a, pair.b).distance, model.parameters().d_a)
        << posed.world.segment_name(pair.a) << " - " << posed.world.segment_name(pair.b)
        << " must start outside the yellow zone";
  }
}

TEST(CollisionWorld, SegmentDistanceIsTheMinimumOverPrimitives) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  std::mt19937_64 rng(5);
  const int chest = model.SegmentIndex("chest");
  const int body = model.SegmentIndex("body");
  const int forearm = model.SegmentIndex("r_forearm");
  for (int trial = 0; trial < 500; ++trial) {
    posed.Pose(model, RandomConfiguration(model, rng));
    for (const int other : {chest, body}) {
      const SegmentDistance d = posed.world.Distance(forearm, other);
      double expected = std::numeric_limits<double>::infinity();
      for (const Primitive& a : posed.world.WorldPrimitives(forearm)) {
        for (const Primitive& b : posed.world.WorldPrimitives(other)) {
          expected = std::min(expected, PrimitiveDistance(a, b).distance);
        }
      }
      ASSERT_EQ(d.distance, expected);
      ASSERT_LT((d.p_WA - d.p_WB - d.distance * d.nhat_BA_W).norm(), 1e-12) << "invariant of SegmentDistance";
      ASSERT_EQ(d.link_a, model.segments()[static_cast<size_t>(forearm)].link);
      ASSERT_EQ(d.link_b, model.segments()[static_cast<size_t>(other)].link);
    }
  }
}

TEST(CollisionWorld, ReportHoldsTheClosestPairAndEveryPairBelowTheThreshold) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  CollisionReport report(64);
  std::mt19937_64 rng(9);
  const double threshold = 0.1;
  int reports_with_near_pairs = 0;
  for (int trial = 0; trial < 500; ++trial) {
    posed.Pose(model, RandomConfiguration(model, rng));
    posed.world.Evaluate(threshold, report);
    ASSERT_EQ(report.num_evaluated, 28);
    double best = std::numeric_limits<double>::infinity();
    std::vector<SegmentPair> expected_near;
    for (const SegmentPair& pair : posed.world.pairs()) {
      const double d = posed.world.Distance(pair.a, pair.b).distance;
      best = std::min(best, d);
      if (d < threshold) expected_near.push_back(pair);
    }
    ASSERT_EQ(report.closest.distance, best);
    ASSERT_EQ(report.near().size(), expected_near.size());
    for (size_t k = 0; k < expected_near.size(); ++k) {
      ASSERT_EQ(report.near()[k].segment_a, expected_near[k].a) << "near pairs keep the pair-list order";
      ASSERT_EQ(report.near()[k].segment_b, expected_near[k].b);
    }
    EXPECT_FALSE(report.truncated);
    reports_with_near_pairs += expected_near.empty() ? 0 : 1;
  }
  EXPECT_GT(reports_with_near_pairs, 100) << "random postures must exercise the yellow-zone list";
}

// Brute force, no broad phase: the first primitive pair (in index order) of least distance.
SegmentDistance BruteForceDistance(const CollisionWorld& world, int a, int b) {
  SegmentDistance best;
  best.segment_a = a;
  best.segment_b = b;
  best.link_a = world.segment_link(a);
  best.link_b = world.segment_link(b);
  best.distance = std::numeric_limits<double>::infinity();
  for (const Primitive& pa : world.WorldPrimitives(a)) {
    for (const Primitive& pb : world.WorldPrimitives(b)) {
      const SignedDistance d = PrimitiveDistance(pa, pb);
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

void ExpectSame(const SegmentDistance& got, const SegmentDistance& want, const std::string& what) {
  ASSERT_EQ(got.segment_a, want.segment_a) << what;
  ASSERT_EQ(got.segment_b, want.segment_b) << what;
  ASSERT_EQ(got.distance, want.distance) << what;
  ASSERT_EQ(got.p_WA, want.p_WA) << what;
  ASSERT_EQ(got.p_WB, want.p_WB) << what;
  ASSERT_EQ(got.nhat_BA_W, want.nhat_BA_W) << what;
}

TEST(CollisionWorld, BroadPhaseChangesNoResultOnAFittedRobot) {
  // TALOS: links fitted with several capsules, long ones beside each other, where the bounding
  // spheres and boxes skip most primitive pairs. Every result must be bit for bit the brute
  // force's: the closest pair (list order breaking ties), near() and near_primitives(), at
  // the controller's thresholds, at one where pass 2 has to find the closest pair, and at none.
  const RobotModel& model = ::pointguard::testing::Talos();
  Posed posed(model);
  CollisionReport report(static_cast<int>(model.collision_pairs().size()));
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 0.3);
  int multi_primitive_near = 0, pass_two = 0;
  for (int trial = 0; trial < 600; ++trial) {
    // Half uniform in the joint ranges (deep overlaps), half around the rest posture (near
    // misses, the controller's working range).
    VectorXd q = RandomConfiguration(model, rng);
    if (trial % 2 == 1) {
      q = model.rest_configuration();
      for (int j = 0; j < model.num_joints(); ++j) {
        q[j] = std::clamp(q[j] + noise(rng), model.joint(j).lower, model.joint(j).upper);
      }
    }
    posed.Pose(model, q);
    const struct {
      double threshold, primitive_threshold;
    } cases[] = {{0.10, 0.04}, {-0.5, -std::numeric_limits<double>::infinity()}, {0.0, 0.0}};
    for (const auto& [threshold, primitive_threshold] : cases) {
      posed.world.Evaluate(threshold, report, primitive_threshold);
      SegmentDistance closest;
      closest.distance = std::numeric_limits<double>::infinity();
      std::vector<SegmentDistance> near, near_primitives;
      for (const SegmentPair& pair : posed.world.pairs()) {
        const SegmentDistance d = BruteForceDistance(posed.world, pair.a, pair.b);
        ExpectSame(posed.world.Distance(pair.a, pair.b), d, "Distance " + posed.world.segment_name(pair.a) + " - " +
                                                                 posed.world.segment_name(pair.b));
        if (d.distance < closest.distance) closest = d;
        if (d.distance < threshold) near.push_back(d);
        if (!(d.distance < primitive_threshold)) continue;
        for (const Primitive& pa : posed.world.WorldPrimitives(pair.a)) {
          for (const Primitive& pb : posed.world.WorldPrimitives(pair.b)) {
            const SignedDistance p = PrimitiveDistance(pa, pb);
            if (!(p.distance < primitive_threshold) || (p.p_A == d.p_WA && p.p_B == d.p_WB)) continue;
            SegmentDistance extra = d;
            extra.distance = p.distance;
            extra.p_WA = p.p_A;
            extra.p_WB = p.p_B;
            extra.nhat_BA_W = p.nhat_BA;
            near_primitives.push_back(extra);
          }
        }
      }
      ExpectSame(report.closest, closest, "closest");
      ASSERT_EQ(report.near().size(), near.size());
      for (size_t k = 0; k < near.size(); ++k) ExpectSame(report.near()[k], near[k], "near " + std::to_string(k));
      ASSERT_FALSE(report.truncated);
      ASSERT_EQ(report.near_primitives().size(), near_primitives.size());
      for (size_t k = 0; k < near_primitives.size(); ++k) {
        ExpectSame(report.near_primitives()[k], near_primitives[k], "near primitive " + std::to_string(k));
      }
      multi_primitive_near += near_primitives.empty() ? 0 : 1;
      pass_two += closest.distance >= std::max(threshold, primitive_threshold) ? 1 : 0;
    }
  }
  EXPECT_GT(multi_primitive_near, 50) << "postures must exercise the further primitive pairs";
  EXPECT_GT(pass_two, 50) << "postures must exercise the search for a closest pair beyond the thresholds";
}

TEST(CollisionWorld, FullReportIsTruncatedNotOverrun) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  posed.Pose(model, model.rest_configuration());
  CollisionReport report(3);
  posed.world.Evaluate(10.0, report);  // every pair is "near"
  EXPECT_EQ(report.near().size(), 3u);
  EXPECT_TRUE(report.truncated);
  EXPECT_EQ(report.num_evaluated, 28);
}

TEST(CollisionWorld, DisabledSegmentsAreSkipped) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  posed.Pose(model, model.rest_configuration());
  CollisionReport report;
  posed.world.SetEnabled(model.SegmentIndex("body"), false);
  posed.world.Evaluate(1.0, report);
  EXPECT_EQ(report.num_evaluated, 24) << "the four pairs with Body must be skipped";
  for (const SegmentDistance& d : report.near()) EXPECT_NE(d.segment_b, model.SegmentIndex("body"));
  posed.world.SetEnabled(model.SegmentIndex("body"), true);
  posed.world.UpdatePoses(posed.ws);
  posed.world.Evaluate(1.0, report);
  EXPECT_EQ(report.num_evaluated, 28);
}

// The body schema of the paper (exp. 7): a grasped object becomes a segment of the hand.
TEST(CollisionWorld, AttachedObjectMovesWithItsLinkAndCanBeReattached) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  const Primitive object = Primitive::MakeCapsule({{0, 0, -0.12}, {0.2, 0, -0.12}, 0.03});
  const int hand_link = model.JointIndex("r_wrist_yaw");
  const int s = posed.world.AddSegment("grasped_object", hand_link, std::span(&object, 1));
  posed.world.AddPair(s, model.SegmentIndex("l_forearm"));
  EXPECT_EQ(posed.world.pairs().size(), 29u);
  std::mt19937_64 rng(21);
  const VectorXd q = RandomConfiguration(model, rng);
  posed.Pose(model, q);
  const Vector3d expected_a = posed.ws.X_WL(hand_link) * object.a;
  EXPECT_TRUE(posed.world.WorldPrimitives(s)[0].a.isApprox(expected_a, 1e-12));
  // Put it down: it stays where it was in W while the hand moves on.
  posed.world.SetLink(s, kWorld);
  posed.world.SetSegmentPose(s, posed.ws.X_WL(hand_link));
  posed.Pose(model, model.rest_configuration());
  EXPECT_TRUE(posed.world.WorldPrimitives(s)[0].a.isApprox(expected_a, 1e-12));
  EXPECT_EQ(posed.world.segment_link(s), kWorld);
}

// Occlusion avoidance (exp. 8): a gaze-line capsule from the camera to the target, moved every
// tick, checked against the arms through its own pair list.
TEST(CollisionWorld, GazeLineFollowsTheTargetThroughItsOwnPairList) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  posed.Pose(model, model.rest_configuration());
  const Vector3d camera = posed.ws.PointInWorld(model.points()[static_cast<size_t>(model.PointIndex("camera"))]);
  const Primitive initial = Primitive::MakeCapsule({camera, camera + Vector3d(1, 0, 0), 0.05});
  const int gaze = posed.world.AddSegment("gaze_right", kWorld, std::span(&initial, 1));
  const std::vector<SegmentPair> gaze_pairs = {{model.SegmentIndex("r_hand"), gaze},
                                               {model.SegmentIndex("r_forearm"), gaze}};
  CollisionReport report(4);
  posed.world.UpdatePoses(posed.ws);
  posed.world.Evaluate(gaze_pairs, 0.04, report);
  EXPECT_EQ(report.num_evaluated, 2);
  EXPECT_TRUE(report.near().empty()) << "looking straight ahead, the hanging arm is out of sight";
  // Look at a target just beside the right hand tip: the hand is now in the line of sight.
  const Vector3d hand_tip = posed.ws.PointInWorld(model.points()[static_cast<size_t>(model.PointIndex("r_hand_tip"))]);
  posed.world.SetPrimitive(gaze, 0, Primitive::MakeCapsule({camera, hand_tip + Vector3d(0.05, 0, 0), 0.05}));
  posed.world.UpdatePoses(posed.ws);
  posed.world.Evaluate(gaze_pairs, 0.04, report);
  EXPECT_LT(report.closest.distance, 0.0);
  EXPECT_EQ(report.closest.segment_b, gaze);
  EXPECT_EQ(report.closest.link_b, kWorld);
  posed.world.SetEnabled(gaze, false);  // switched off just before grasping
  posed.world.Evaluate(gaze_pairs, 0.04, report);
  EXPECT_EQ(report.num_evaluated, 0);
}

// The walking pattern moves leg segments, which are fixed to B, within B.
TEST(CollisionWorld, SegmentPoseMovesALegWithinB) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  posed.Pose(model, model.rest_configuration());
  const int thigh = model.SegmentIndex("r_thigh");
  const Vector3d before = posed.world.WorldPrimitives(thigh)[0].a;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  X_BS.translation() = Vector3d(0.1, 0, 0);
  posed.world.SetSegmentPose(thigh, X_BS);
  posed.world.UpdatePoses(posed.ws);
  EXPECT_TRUE(posed.world.WorldPrimitives(thigh)[0].a.isApprox(before + Vector3d(0.1, 0, 0), 1e-12));
}

TEST(CollisionWorld, SetUpErrorsAreReported) {
  const RobotModel& model = Humanoid();
  CollisionWorld world(model, /*extra_segments=*/1, /*extra_primitives=*/1, /*extra_pairs=*/0);
  const Primitive p = Primitive::MakeSphere({{0, 0, 0}, 0.1});
  EXPECT_THROW(world.AddSegment("head", kWorld, std::span(&p, 1)), std::runtime_error) << "duplicate name";
  EXPECT_THROW(world.AddSegment("x", 99, std::span(&p, 1)), std::runtime_error) << "unknown link";
  const Primitive bad = Primitive::MakeSphere({{0, 0, 0}, 0.0});
  EXPECT_THROW(world.AddSegment("x", kWorld, std::span(&bad, 1)), std::runtime_error) << "zero radius";
  const int s = world.AddSegment("ball", kWorld, std::span(&p, 1));
  EXPECT_THROW(world.AddSegment("ball2", kWorld, std::span(&p, 1)), std::runtime_error) << "capacity";
  EXPECT_THROW(world.AddPair(s, 0), std::runtime_error) << "no room for pairs";
  EXPECT_THROW(world.AddPair(s, s), std::runtime_error) << "a segment with itself";
}

// A segment's own velocity within its link is a rigid motion, rotated into W with the link:
// v(p) = R_WL v_L + (R_WL w_L) x (p - o_L). Zero until set, for every other segment.
TEST(CollisionWorld, SegmentVelocityIsARigidMotionInTheLinkFrame) {
  const RobotModel& model = Humanoid();
  Posed posed(model);
  VectorXd q = model.rest_configuration();
  q[model.JointIndex("heel_yaw")] = 0.5;  // B turned: the velocity must be rotated into W
  q[model.JointIndex("heel_x")] = 0.3;
  const int thigh = model.SegmentIndex("r_thigh");
  const Vector3d v_L(0.1, 0.0, 0.0), w_L(0.0, 2.0, 0.0);
  posed.world.SetSegmentVelocity(thigh, v_L, w_L);
  posed.Pose(model, q);
  const Eigen::Isometry3d& X_WL = posed.ws.X_WL(posed.world.segment_link(thigh));
  const Vector3d p_W = posed.world.WorldPrimitives(thigh)[0].b;
  const Vector3d expected = X_WL.linear() * (v_L + w_L.cross(X_WL.inverse() * p_W));
  EXPECT_NEAR((posed.world.SegmentPointVelocity(thigh, p_W) - expected).norm(), 0.0, 1e-12);
  EXPECT_EQ(posed.world.SegmentPointVelocity(model.SegmentIndex("l_thigh"), p_W), Vector3d::Zero());
  posed.world.SetSegmentVelocity(thigh, Vector3d::Zero(), Vector3d::Zero());
  EXPECT_EQ(posed.world.SegmentPointVelocity(thigh, p_W), Vector3d::Zero()) << "cleared";
}

}  // namespace
}  // namespace pointguard::control
