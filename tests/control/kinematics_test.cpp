// Forward kinematics and Jacobians of the humanoid: frames at rest, invariance of B-frame
// quantities under heel motion, and analytic Jacobians against central finite differences on
// random configurations across the joint ranges.
#include "pointguard/control/kinematics.h"

#include <gtest/gtest.h>

#include <random>

#include "humanoid_fixture.h"
#include "pointguard/control/collision_world.h"

namespace pointguard::control {
namespace {

using Eigen::Matrix3Xd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using testing::Humanoid;
using testing::RandomConfiguration;

constexpr double kStep = 1e-6;            // central differences: truncation ~1e-13, rounding ~1e-9
constexpr double kRelativeTolerance = 1e-6;

// Central-difference Jacobian of a function of q with values in R^m.
template <typename F>
Eigen::MatrixXd FiniteDifference(const VectorXd& q, int rows, F f, double step = kStep) {
  Eigen::MatrixXd J(rows, q.size());
  for (int j = 0; j < q.size(); ++j) {
    VectorXd plus = q, minus = q;
    plus[j] += step;
    minus[j] -= step;
    J.col(j) = (f(plus) - f(minus)) / (2.0 * step);
  }
  return J;
}

double RelativeError(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric) {
  return (analytic - numeric).norm() / std::max(analytic.norm(), 1e-12);
}

TEST(Kinematics, HumanoidHasThePapersStructure) {
  const RobotModel& model = Humanoid();
  EXPECT_EQ(model.num_joints(), 21) << "paper: 5 per arm, 2 head, 6 virtual link, 3 heel";
  EXPECT_EQ(model.segments().size(), 17u) << "paper Fig. 1: 17 segments";
  EXPECT_EQ(model.collision_pairs().size(), 28u) << "paper Sec. IV-A: 28 pairs";
  EXPECT_EQ(model.GroupJoints("heel").size(), 3u);
  EXPECT_EQ(model.GroupJoints("torso").size(), 6u);
  EXPECT_EQ(model.GroupJoints("head").size(), 2u);
  EXPECT_EQ(model.GroupJoints("right_arm").size(), 5u);
  EXPECT_EQ(model.GroupJoints("left_arm").size(), 5u);
  ASSERT_EQ(model.avoidance_joints().size(), 8u) << "3 shoulder joints and the elbow per arm";
  for (const int j : model.avoidance_joints()) {
    const std::string& name = model.joint(j).name;
    EXPECT_TRUE(name.find("shoulder") != std::string::npos || name.find("elbow") != std::string::npos)
        << name << " must not be used by collision avoidance";
  }
  EXPECT_EQ(model.joint(model.base_link()).name, "heel_yaw");
  EXPECT_EQ(model.joint(model.upper_body_link()).name, "torso_yaw");
}

TEST(Kinematics, RestPoseMatchesTheDocumentedDimensions) {
  const RobotModel& model = Humanoid();
  KinematicsWorkspace ws(model);
  ForwardKinematics(model, model.rest_configuration(), ws);
  EXPECT_TRUE(ws.X_WB().isApprox(Eigen::Isometry3d::Identity())) << "heel at the origin at rest";
  EXPECT_TRUE(ws.X_WL(model.JointIndex("r_shoulder_pitch")).translation().isApprox(Vector3d(0, -0.17, 1.0)));
  EXPECT_TRUE(ws.X_WL(model.JointIndex("l_shoulder_pitch")).translation().isApprox(Vector3d(0, 0.17, 1.0)));
  EXPECT_TRUE(ws.X_WL(model.upper_body_link()).translation().isApprox(Vector3d(0, 0, 0.6)));
  // Top of the head: 1.30 m, ASIMO's height (tilt does not move a sphere's top much; use q=0).
  VectorXd q = model.rest_configuration();
  q[model.JointIndex("head_tilt")] = 0.0;
  ForwardKinematics(model, q, ws);
  const Primitive& head = model.segments()[static_cast<size_t>(model.SegmentIndex("head"))].primitives[0];
  EXPECT_NEAR((ws.X_WL(model.JointIndex("head_tilt")) * head.a).z() + head.radius, 1.30, 1e-12);
  EXPECT_TRUE(ws.X_WL(kWorld).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(Kinematics, HeelMotionMovesEveryLinkButNoneInB) {
  const RobotModel& model = Humanoid();
  std::mt19937_64 rng(3);
  KinematicsWorkspace ws(model), moved(model);
  const VectorXd q = RandomConfiguration(model, rng);
  VectorXd q_walked = q;
  q_walked[model.JointIndex("heel_x")] += 1.5;
  q_walked[model.JointIndex("heel_yaw")] += 0.7;
  ForwardKinematics(model, q, ws);
  ForwardKinematics(model, q_walked, moved);
  for (int link = 0; link < model.num_joints(); ++link) {
    if (model.joint(link).group == "heel") continue;
    EXPECT_TRUE(moved.X_BL(link).isApprox(ws.X_BL(link), 1e-12)) << model.joint(link).name << " must not move in B";
    EXPECT_TRUE(moved.X_WL(link).isApprox(moved.X_WB() * moved.X_BL(link), 1e-12)) << "X_WL = X_WB X_BL";
  }
}

TEST(Kinematics, PointJacobianMatchesFiniteDifferences) {
  const RobotModel& model = Humanoid();
  const int n = model.num_joints();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> offset(-0.3, 0.3);
  KinematicsWorkspace ws(model), probe(model);
  Matrix3Xd J(3, n);
  for (int trial = 0; trial < 200 && !HasFailure(); ++trial) {
    const VectorXd q = RandomConfiguration(model, rng);
    ForwardKinematics(model, q, ws);
    for (int link = 0; link < n; ++link) {
      const Vector3d p_LP(offset(rng), offset(rng), offset(rng));
      PointJacobian(model, ws, link, ws.PointInWorld(link, p_LP), J);
      const Eigen::MatrixXd J_fd = FiniteDifference(q, 3, [&](const VectorXd& x) -> VectorXd {
        ForwardKinematics(model, x, probe);
        return probe.PointInWorld(link, p_LP);
      });
      EXPECT_LE(RelativeError(J, J_fd), kRelativeTolerance) << "link " << model.joint(link).name << " trial " << trial;
      for (int j = 0; j < n; ++j) {
        if (!model.Moves(j, link)) {
          EXPECT_TRUE(J.col(j).isZero(0.0)) << "column of a non-ancestor must be exactly zero";
        }
      }
    }
  }
}

TEST(Kinematics, PointJacobianOfTheWorldIsZero) {
  const RobotModel& model = Humanoid();
  KinematicsWorkspace ws(model);
  Matrix3Xd J = Matrix3Xd::Ones(3, model.num_joints());
  PointJacobian(model, ws, kWorld, Vector3d(1, 2, 3), J);
  EXPECT_TRUE(J.isZero(0.0));
}

TEST(Kinematics, RelativeNormalJacobianMatchesFiniteDifferences) {
  const RobotModel& model = Humanoid();
  const int n = model.num_joints();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> offset(-0.3, 0.3);
  std::uniform_int_distribution<int> any_link(kWorld, n - 1);
  KinematicsWorkspace ws(model), probe(model);
  Eigen::RowVectorXd J_y(n);
  Eigen::RowVectorXd J_subset(static_cast<Eigen::Index>(model.avoidance_joints().size()));
  for (int trial = 0; trial < 2000 && !HasFailure(); ++trial) {
    const VectorXd q = RandomConfiguration(model, rng);
    ForwardKinematics(model, q, ws);
    const int link_a = any_link(rng), link_b = any_link(rng);
    const Vector3d p_LA(offset(rng), offset(rng), offset(rng)), p_LB(offset(rng), offset(rng), offset(rng));
    const Vector3d nhat = Vector3d(offset(rng), offset(rng), offset(rng)).normalized();
    RelativeNormalJacobian(model, ws, link_a, ws.PointInWorld(link_a, p_LA), link_b, ws.PointInWorld(link_b, p_LB),
                           nhat, model.all_joints(), J_y);
    const Eigen::MatrixXd J_fd = FiniteDifference(q, 1, [&](const VectorXd& x) -> VectorXd {
      ForwardKinematics(model, x, probe);
      return Eigen::Matrix<double, 1, 1>(nhat.dot(probe.PointInWorld(link_a, p_LA) - probe.PointInWorld(link_b, p_LB)));
    });
    if (J_y.norm() > 0.0 || J_fd.norm() > 0.0) {
      EXPECT_LE(RelativeError(J_y, J_fd), kRelativeTolerance) << "trial " << trial;
    }
    // Restricting to a subset picks the same columns.
    RelativeNormalJacobian(model, ws, link_a, ws.PointInWorld(link_a, p_LA), link_b, ws.PointInWorld(link_b, p_LB),
                           nhat, model.avoidance_joints(), J_subset);
    for (size_t k = 0; k < model.avoidance_joints().size(); ++k) {
      EXPECT_EQ(J_subset[static_cast<Eigen::Index>(k)], J_y[model.avoidance_joints()[k]]);
    }
  }
}

// By the envelope theorem the derivative of the closest distance is n^T (J_A - J_B) at the
// witness points, wherever the closest points are unique: the Jacobian the controller uses is
// the true rate of change of d. The heel stays at the origin: self-distances do not depend on
// it, and 50 m coordinates would add rounding noise to the differences of small distances.
TEST(Kinematics, RelativeNormalJacobianIsTheRateOfChangeOfTheClosestDistance) {
  const RobotModel& model = Humanoid();
  const int n = model.num_joints();
  std::mt19937_64 rng(17);
  KinematicsWorkspace ws(model), probe(model);
  CollisionWorld world(model), probe_world(model);
  Eigen::RowVectorXd J_y(n);
  int checked = 0;
  for (int trial = 0; trial < 300 && !HasFailure(); ++trial) {
    VectorXd q = RandomConfiguration(model, rng);
    for (const int j : model.GroupJoints("heel")) q[j] = 0.0;
    ForwardKinematics(model, q, ws);
    world.UpdatePoses(ws);
    for (const SegmentPair& pair : world.pairs()) {
      // Single-primitive pairs only: a min over primitives has kinks where the minimum switches.
      if (world.num_primitives(pair.a) != 1 || world.num_primitives(pair.b) != 1) continue;
      const SegmentDistance d = world.Distance(pair.a, pair.b);
      if (d.distance < 0.01) continue;
      RelativeNormalJacobian(model, ws, d.link_a, d.p_WA, d.link_b, d.p_WB, d.nhat_BA_W, model.all_joints(), J_y);
      const Eigen::MatrixXd J_fd = FiniteDifference(q, 1, [&](const VectorXd& x) -> VectorXd {
        ForwardKinematics(model, x, probe);
        probe_world.UpdatePoses(probe);
        return Eigen::Matrix<double, 1, 1>(probe_world.Distance(pair.a, pair.b).distance);
      });
      EXPECT_LE(RelativeError(J_y, J_fd), kRelativeTolerance)
          << world.segment_name(pair.a) << " - " << world.segment_name(pair.b) << " trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace
}  // namespace pointguard::control
