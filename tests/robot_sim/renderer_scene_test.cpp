// The default head rig, the robot as occluders, and the target-motion scenarios.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/stereo_renderer.h"
#include "pointguard/robot_sim/target_motion.h"

namespace pointguard::robot_sim {
namespace {

using Eigen::Vector3d;

// The repository's model, found from the compile-time source path (ctest's environment
// need not carry POINTGUARD_SOURCE_DIR).
std::filesystem::path ModelPath() {
  return std::filesystem::path(POINTGUARD_SOURCE_DIR) / "robot_sim" / "models" / "humanoid.yaml";
}

struct Robot {
  control::RobotModel model = LoadRobotModel(ModelPath());
  control::KinematicsWorkspace ws{model};

  template <std::size_t N>
  explicit Robot(const std::array<std::pair<std::string_view, double>, N>& posture) {
    Eigen::VectorXd q = model.rest_configuration();
    for (const auto& [joint, value] : posture) q[model.JointIndex(joint)] = value;
    control::ForwardKinematics(model, q, ws);
  }
};

TEST(HeadRig, MatchesAHumanoidHead) {
  const Robot robot(kGeneratePosture);
  const calibration::StereoRig rig = HumanoidHeadRig(640, 480, 10, robot.model, robot.ws);
  EXPECT_NEAR(rig.BaselineM(), kHeadBaselineM, 1e-12);
  EXPECT_TRUE(rig.X_BC1.isApprox(rig.X_BC0 * rig.X_C0C1(), 1e-12));
  EXPECT_TRUE(HeadCameraPose(robot.model, robot.ws).isApprox(rig.X_BC0, 1e-12));
  const Vector3d p_BC0 = rig.X_BC0.translation();
  EXPECT_NEAR(p_BC0.z(), 1.16, 0.03) << "eye height of a 1.3 m humanoid";
  EXPECT_GT(p_BC0.y(), 0) << "C0 is the left camera (y left in B)";
  // Looking forward and 0.35 rad down: the optical axis in B.
  const Vector3d z_B = rig.X_BC0.linear().col(2);
  EXPECT_NEAR(std::asin(-z_B.z()), 0.35, 1e-9);
  EXPECT_GT(z_B.x(), 0.9);
  EXPECT_NEAR(2 * std::atan(320 / rig.cam0.fu), 70 * M_PI / 180, 0.02) << "70 deg horizontal field";
}

TEST(HeadRig, IntrinsicsScaleWithTheResolution) {
  const Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  const calibration::StereoRig vga = HumanoidHeadRig(640, 480, 10, X_BL, Vector3d::Zero());
  const calibration::StereoRig half = HumanoidHeadRig(320, 240, 10, X_BL, Vector3d::Zero());
  EXPECT_NEAR(half.cam0.fu, vga.cam0.fu / 2, 1e-12);
  EXPECT_NEAR(half.cam0.cu, (vga.cam0.cu + 0.5) / 2 - 0.5, 1e-12);
  EXPECT_THROW(HumanoidHeadRig(0, 480, 10, X_BL, Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(HumanoidHeadRig(640, 480, 0, X_BL, Vector3d::Zero()), std::invalid_argument);
}

TEST(RobotOccluders, EveryPrimitiveButTheHeadInB) {
  const Robot robot(kGeneratePosture);
  std::size_t primitives = 0;
  for (const control::Segment& segment : robot.model.segments()) {
    if (segment.name != "head") primitives += segment.primitives.size();
  }
  const std::vector<Occluder> occluders = RobotOccluders(robot.model, robot.ws);
  ASSERT_EQ(occluders.size(), primitives);
  const control::Segment& hand = robot.model.segments()[static_cast<std::size_t>(robot.model.SegmentIndex("r_hand"))];
  const Vector3d p_B = robot.ws.X_BL(hand.link) * hand.primitives[0].a;
  bool found = false;
  for (const Occluder& o : occluders) found = found || (o.p_BA - p_B).norm() < 1e-12;
  EXPECT_TRUE(found) << "the right hand's capsule end, transformed to B";
}

TEST(TargetMotion, ScenariosAreDeterministicAndUnknownOnesRejected) {
  const Vector3d p_BC(0.1, 0, 1.16);
  for (const std::string& name : TargetMotion::Names()) {
    const TargetMotion a(name, 9, 6.0, p_BC, Vector3d(0.45, 0, 0.91));
    const TargetMotion b(name, 9, 6.0, p_BC, Vector3d(0.45, 0, 0.91));
    for (double t = 0; t <= 6.0; t += 0.7) {
      EXPECT_TRUE(a.Poses(t)[0].isApprox(b.Poses(t)[0], 0)) << name << " at " << t;
      EXPECT_TRUE(a.Poses(t)[1].isApprox(b.Poses(t)[1], 0)) << name << " at " << t;
    }
  }
  EXPECT_THROW(TargetMotion("spiral", 1, 1, p_BC), std::invalid_argument);
  EXPECT_THROW(TargetMotion("arc", 1, 0, p_BC), std::invalid_argument);
  const TargetMotion walk1("random_walk", 1, 5, p_BC), walk2("random_walk", 2, 5, p_BC);
  EXPECT_GT((walk1.Poses(4)[0].translation() - walk2.Poses(4)[0].translation()).norm(), 1e-3)
      << "another seed, another walk";
}

TEST(TargetMotion, ArcTargetsTurnCounterClockwiseSeenFromTheRobot) {
  const TargetMotion arc("arc", 1, 10, Vector3d(0.1, 0, 1.16));
  const Vector3d centre(0.72, 0, 0.92);
  for (std::size_t i = 0; i < 2; ++i) {
    double previous = -1e9;
    for (double t = 0.5; t <= 9.5; t += 0.5) {
      const Vector3d p = arc.Poses(t)[i].translation() - centre;
      // Angle in the robot's view plane (right = -y, up = +z), unwrapped.
      double angle = std::atan2(p.z(), -p.y());
      while (angle < previous - M_PI) angle += 2 * M_PI;
      EXPECT_GT(angle, previous) << "target " << i << " at t = " << t;
      previous = angle;
    }
  }
}

TEST(TargetMotion, TargetsFaceTheCameraWithinReachAndInView) {
  const Robot robot(kGeneratePosture);
  const calibration::StereoRig rig = HumanoidHeadRig(640, 480, 10, robot.model, robot.ws);
  const Vector3d p_BC = rig.X_BC0.translation();
  for (const char* name : {"arc", "static", "random_walk", "fast"}) {
    const TargetMotion motion(name, 3, 20, p_BC);
    int in_view = 0, total = 0;
    for (double t = 0; t <= 20; t += 0.25) {
      for (const Eigen::Isometry3d& X_BT : motion.Poses(t)) {
        const Vector3d p_C0T = rig.X_BC0.inverse() * X_BT.translation();
        EXPECT_GT(p_C0T.norm(), 0.4) << name;
        EXPECT_LT(p_C0T.norm(), 1.2) << name;
        EXPECT_GT(X_BT.linear().col(2).dot(X_BT.translation() - p_BC), 0) << name << ": faces the camera";
        const auto uv = rig.cam0.Project(p_C0T);
        in_view += uv && rig.cam0.InImage(*uv);
        ++total;
      }
    }
    EXPECT_GE(in_view, total * 95 / 100) << name << ": targets should stay in view";
  }
}

TEST(TargetMotion, OccludedTargetPassesBehindTheRaisedHand) {
  const Robot robot(kOccludedPosture);
  const calibration::StereoRig rig = HumanoidHeadRig(320, 240, 10, robot.model, robot.ws);
  const control::Segment& hand = robot.model.segments()[static_cast<std::size_t>(robot.model.SegmentIndex("r_hand"))];
  const Vector3d p_B_hand = robot.ws.X_BL(hand.link) * (0.5 * (hand.primitives[0].a + hand.primitives[0].b));
  const Vector3d p_BC = 0.5 * (rig.X_BC0.translation() + rig.X_BC1.translation());
  const TargetMotion motion("occluded", 1, 8, p_BC, p_B_hand);
  StereoRenderer renderer(rig, {}, Background{});
  Scene scene;
  scene.occluders = RobotOccluders(robot.model, robot.ws);
  const auto state_at = [&](double t) {
    const auto X_BT = motion.Poses(t);
    scene.targets = {{0, X_BT[0]}, {1, X_BT[1]}};
    return renderer.Render(scene, 0).left.targets;
  };
  EXPECT_EQ(state_at(0)[0].visibility, datasets::Visibility::kVisible) << "starts clear of the hand";
  const std::vector<TargetView> middle = state_at(4);
  EXPECT_EQ(middle[0].visibility, datasets::Visibility::kOccluded) << "behind the hand half-way";
  EXPECT_LT(middle[0].visible_fraction, 0.5);
  EXPECT_EQ(middle[1].visibility, datasets::Visibility::kVisible) << "the left target stays clear";
  EXPECT_EQ(state_at(8)[0].visibility, datasets::Visibility::kVisible) << "clear again at the end";
}

}  // namespace
}  // namespace pointguard::robot_sim
