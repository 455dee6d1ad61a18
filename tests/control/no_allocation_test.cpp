// The 200 Hz step allocates nothing after set-up: forward kinematics, every Jacobian, the
// distances and the collision world's run-time calls, counted by support/allocation_counter.h
// around the code under test, with Eigen's own guard switched on as well.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "humanoid_fixture.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/distance.h"
#include "pointguard/control/kinematics.h"
#include "support/allocation_counter.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

using ::pointguard::testing::AllocationCounter;

TEST(NoAllocation, CounterSeesAnAllocation) {
  AllocationCounter counter;
  auto* volatile p = new std::vector<int>(100);
  const std::int64_t count = counter.Stop();
  delete p;
  EXPECT_GE(count, 2) << "the counter must see operator new (the vector and its buffer)";
}

TEST(NoAllocation, CounterSeesAnEigenAllocation) {
  AllocationCounter counter(/*eigen_guard=*/false);
  Eigen::VectorXd v = Eigen::VectorXd::Ones(100);
  const std::int64_t count = counter.Stop();
  EXPECT_EQ(v.sum(), 100.0);
  EXPECT_GE(count, 1) << "the counter must see Eigen's heap allocations";
}

TEST(NoAllocation, ControlStepAllocatesNothingAfterSetUp) {
  // Set-up: everything that may allocate.
  const RobotModel& model = testing::Humanoid();
  const int n = model.num_joints();
  KinematicsWorkspace ws(model);
  CollisionWorld world(model);
  const Primitive object = Primitive::MakeCapsule({{0, 0, -0.12}, {0.2, 0, -0.12}, 0.03});
  const int held = world.AddSegment("held_object", model.JointIndex("r_wrist_yaw"), std::span(&object, 1));
  const int gaze = world.AddSegment("gaze", kWorld, std::span(&object, 1));
  world.AddPair(held, model.SegmentIndex("l_forearm"));
  const std::vector<SegmentPair> gaze_pairs = {{model.SegmentIndex("r_hand"), gaze}};
  CollisionReport report(64), gaze_report(4);
  Eigen::Matrix3Xd J_right(3, n), J_left(3, n);
  // Zeroed: the rows past report.near() are summed into the checksum too (uninitialised, they
  // made it NaN whenever the heap held one there).
  Eigen::MatrixXd J_near = Eigen::MatrixXd::Zero(64, static_cast<Eigen::Index>(model.avoidance_joints().size()));
  const BodyPoint& right_tip = model.points()[static_cast<size_t>(model.PointIndex("r_hand_tip"))];
  const BodyPoint& left_tip = model.points()[static_cast<size_t>(model.PointIndex("l_hand_tip"))];
  const BodyPoint& camera = model.points()[static_cast<size_t>(model.PointIndex("camera"))];
  std::mt19937_64 rng(1);
  std::vector<VectorXd> configurations;
  for (int i = 0; i < 200; ++i) configurations.push_back(testing::RandomConfiguration(model, rng));
  double checksum = 0.0;

  AllocationCounter counter;
  for (const VectorXd& q : configurations) {
    ForwardKinematics(model, q, ws);
    const Vector3d p_camera = ws.PointInWorld(camera);
    const Vector3d p_right = ws.PointInWorld(right_tip);
    world.SetPrimitive(gaze, 0, Primitive::MakeCapsule({p_camera, p_right + Vector3d(0.3, 0, 0), 0.05}));
    world.SetEnabled(gaze, q[0] > 0.0);
    Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
    X_BS.translation().x() = 0.01 * q[1];
    world.SetSegmentPose(model.SegmentIndex("r_foot"), X_BS);
    world.UpdatePoses(ws);
    world.Evaluate(model.parameters().d_a * 5.0, report);
    world.Evaluate(gaze_pairs, model.parameters().d_a, gaze_report);
    PointJacobian(model, ws, right_tip.link, p_right, J_right);
    PointJacobian(model, ws, left_tip.link, ws.PointInWorld(left_tip), J_left);
    const SegmentDistance& c = report.closest;
    for (size_t k = 0; k < report.near().size(); ++k) {
      const SegmentDistance& d = report.near()[k];
      RelativeNormalJacobian(model, ws, d.link_a, d.p_WA, d.link_b, d.p_WB, d.nhat_BA_W, model.avoidance_joints(),
                             J_near.row(static_cast<Eigen::Index>(k)));
    }
    const SignedDistance s = CapsuleCapsuleDistance({p_camera, p_right, 0.05}, {c.p_WA, c.p_WB, 0.02});
    checksum += c.distance + J_right.sum() + J_left.sum() + J_near.sum() + s.distance +
                SphereSphereDistance({p_camera, 0.1}, {p_right, 0.1}).distance +
                SphereCapsuleDistance({p_camera, 0.1}, {c.p_WA, c.p_WB, 0.02}).distance;
  }
  const long allocations = counter.Stop();
  EXPECT_EQ(allocations, 0) << "the control step must not allocate after set-up";
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace pointguard::control
