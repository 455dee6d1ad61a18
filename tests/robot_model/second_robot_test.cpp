// A second robot, written here as a new user's would be: mixed primitives and meshes (OBJ by a
// relative path and by package://), no SRDF, no neck (cameras fixed in the chest), a
// continuous wrist, a locked leg, a 1 mm sphere and a link with only visual geometry.
#include <gtest/gtest.h>

#include <numbers>

#include "pointguard/control/controller.h"
#include "pointguard/robot_model/import.h"
#include "support/scratch_dir.h"

namespace pointguard::robot_model {
namespace {


// A 0.2 m forearm shell along -z: an 8-corner prism, as an OBJ.
constexpr const char* kForearmObj = R"(# forearm
v -0.03 -0.03 0.0
v 0.03 -0.03 0.0
v 0.03 0.03 0.0
v -0.03 0.03 0.0
v -0.025 -0.025 -0.2
v 0.025 -0.025 -0.2
v 0.025 0.025 -0.2
v -0.025 0.025 -0.2
f 1 2 3
f 1 3 4
f 5 7 6
f 5 8 7
f 1 5 6
f 1 6 2
f 2 6 7
f 2 7 3
f 3 7 8
f 3 8 4
f 4 8 5
f 4 5 1
)";

std::string Arm(const std::string& s, double y, const std::string& mesh) {
  const std::string side = s == "r" ? "right" : "left";
  return R"(
  <joint name=")" + s + R"(_shoulder" type="revolute"><parent link="chest"/><child link=")" + s + R"(_upper"/>
    <origin xyz="0 )" + std::to_string(y) + R"( 0.25"/><axis xyz="0 1 0"/><limit lower="-3" upper="1" velocity="100" effort="1"/></joint>
  <link name=")" + s + R"(_upper"><collision><origin xyz="0 0 -0.12"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>
  <joint name=")" + s + R"(_roll" type="revolute"><parent link=")" + s + R"(_upper"/><child link=")" + s + R"(_upper2"/>
    <axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" velocity="3" effort="1"/></joint>
  <link name=")" + s + R"(_upper2"/>
  <joint name=")" + s + R"(_elbow" type="revolute"><parent link=")" + s + R"(_upper2"/><child link=")" + s + R"(_fore"/>
    <origin xyz="0 0 -0.25"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0" velocity="3" effort="1"/></joint>
  <link name=")" + s + R"(_fore"><collision><geometry><mesh filename=")" + mesh + R"("/></geometry></collision></link>
  <joint name=")" + s + R"(_wrist" type="continuous"><parent link=")" + s + R"(_fore"/><child link=")" + s + R"(_hand"/>
    <origin xyz="0 0 -0.22"/><axis xyz="0 0 1"/></joint>
  <link name=")" + s + R"(_hand"><collision><origin xyz="0 0 -0.05"/><geometry><sphere radius="0.04"/></geometry></collision></link>
)";
}

std::string ToyUrdf() {
  return R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="pelvis"><collision><geometry><box size="0.2 0.3 0.15"/></geometry></collision></link>
  <joint name="waist" type="revolute"><parent link="pelvis"/><child link="chest"/>
    <origin xyz="0 0 0.15"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" velocity="1" effort="1"/></joint>
  <link name="chest">
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.12" length="0.25"/></geometry></collision>
    <collision><origin xyz="-0.1 0 0.15"/><geometry><sphere radius="0.001"/></geometry></collision>
  </link>
  <joint name="camera_mount" type="fixed"><parent link="chest"/><child link="camera_link"/><origin xyz="0.12 0 0.25"/></joint>
  <link name="camera_link"><visual><geometry><box size="0.02 0.1 0.02"/></geometry></visual></link>
  <joint name="r_hip" type="revolute"><parent link="pelvis"/><child link="r_leg"/>
    <origin xyz="0 -0.08 -0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="r_leg"><collision><origin xyz="0 0 -0.25"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision></link>
)" + Arm("r", -0.2, "meshes/forearm.obj") +
         Arm("l", 0.2, "package://toy_description/meshes/forearm.obj") + "</robot>\n";
}

constexpr const char* kToyFile = R"(urdf: urdf/toy.urdf
package_paths: [share]
rest: {r_elbow: -0.5, l_elbow: -0.5, r_shoulder: -0.2, l_shoulder: -0.2, r_roll: -0.3, l_roll: 0.3}
locked_joints: [r_hip]
hands:
  right: {link: r_hand, tip_xyz: [0, 0, -0.09], avoidance_joints: [r_shoulder, r_roll, r_elbow]}
  left: {link: l_hand, tip_xyz: [0, 0, -0.09], avoidance_joints: [l_shoulder, l_roll, l_elbow]}
camera: {link: camera_link, rpy: [-1.5707963268, 0, -1.5707963268], baseline: 0.06}
gaze_joints: []
torso_links: [chest]
collision_samples: 2000
collision_seed: 4
)";

class SecondRobot : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_.Write("robot/urdf/toy.urdf", ToyUrdf());
    dir_.Write("robot/urdf/meshes/forearm.obj", kForearmObj);  // relative to the URDF
    dir_.Write("robot/share/toy_description/meshes/forearm.obj", kForearmObj);
    file_ = dir_.Write("robot/toy.yaml", kToyFile);
  }
  pointguard::testing::ScratchDir dir_;
  std::filesystem::path file_;
};

TEST_F(SecondRobot, ImportsWithEveryKindOfGeometryAndNoSrdf) {
  const ImportedRobot robot = ImportRobot(file_);
  const control::RobotModel model(robot.description);
  EXPECT_EQ(model.num_joints(), 3 + 1 + 4 + 4);  // heel, waist, two 4-joint arms; the hip is locked
  EXPECT_EQ(model.joint(model.JointIndex("waist")).group, "torso");
  EXPECT_EQ(model.joint(model.JointIndex("r_wrist")).group, "right_arm");
  EXPECT_FALSE(model.joint(model.JointIndex("r_wrist")).avoidance);
  // Continuous: +-pi. URDF speeds above the native arm's 2.5 rad/s are capped.
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("r_wrist")).lower, -std::numbers::pi);
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("r_wrist")).upper, std::numbers::pi);
  EXPECT_DOUBLE_EQ(model.joint(model.JointIndex("r_shoulder")).velocity, 2.5);
  // Segments: pelvis (with the locked leg separate), chest, 3 per arm.
  EXPECT_EQ(model.segments().size(), 2u + 1u + 6u);
  std::map<std::string, int> sources;
  for (const ElementFit& f : robot.report.fits) {
    ++sources[f.source];
    EXPECT_EQ(f.enclosed_fraction, 1.0) << f.link;
  }
  EXPECT_EQ(sources["mesh"], 2);
  EXPECT_EQ(sources["cylinder"], 4);
  EXPECT_EQ(sources["box"], 1);
  EXPECT_EQ(sources["sphere"], 3);
  // No SRDF: sampled; the seeded sampling skips pairs never in contact.
  EXPECT_EQ(robot.report.matrix.samples, 2000);
  EXPECT_GT(robot.report.matrix.Count(SkipReason::kNeverInContact), 0);
  EXPECT_GT(robot.report.matrix.Count(SkipReason::kAdjacent), 0);
  // The locked leg hangs off the pelvis by a URDF joint: adjacent, whatever its lock.
  bool leg_skipped = false;
  for (const SkippedPair& s : robot.report.matrix.skipped) leg_skipped = leg_skipped || Canonical(s.a, s.b) == Canonical("pelvis", "r_leg");
  EXPECT_TRUE(leg_skipped);
  // Degenerate geometry is reported, never silent.
  bool tiny = false, visual_only = false;
  for (const std::string& w : robot.report.warnings) {
    tiny = tiny || (w.find("chest") != std::string::npos && w.find("0.001") != std::string::npos);
    visual_only = visual_only || w.find("camera_link") != std::string::npos;
  }
  EXPECT_TRUE(tiny);
  EXPECT_TRUE(visual_only);
}

TEST_F(SecondRobot, TheSameSeedGivesTheSameMatrix) {
  const ImportedRobot a = ImportRobot(file_);
  const ImportedRobot b = ImportRobot(file_);
  EXPECT_EQ(a.report.matrix.active, b.report.matrix.active);
  EXPECT_EQ(a.description.pairs, b.description.pairs);
}

TEST_F(SecondRobot, PairsAreTheHandsDistalSegmentsAgainstTheRest) {
  const ImportedRobot robot = ImportRobot(file_);
  ASSERT_FALSE(robot.description.pairs.empty());
  for (const auto& [arm, other] : robot.description.pairs) {
    // The arm side is moved by an elbow (each hand's last avoidance joint).
    EXPECT_TRUE(arm.rfind("r_fore", 0) == 0 || arm.rfind("r_hand", 0) == 0 || arm.rfind("l_fore", 0) == 0 ||
                arm.rfind("l_hand", 0) == 0)
        << arm << " / " << other;
    EXPECT_NE(other, arm);
  }
}

TEST_F(SecondRobot, TodaysControllerDrivesIt) {
  const ImportedRobot robot = ImportRobot(file_);
  const control::RobotModel model(robot.description);
  control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  control::Controller controller(model, config);
  Eigen::VectorXd q = model.rest_configuration();
  controller.SetTarget(control::Hand::kRight, {0.3, -0.2, 0.3});
  controller.SetTarget(control::Hand::kLeft, {0.3, 0.2, 0.3});
  for (int tick = 0; tick < 400; ++tick) {
    const control::StepResult& r = controller.Step(q);
    ASSERT_EQ(r.status, control::StepStatus::kOk) << "tick " << tick;
    q += config.dt * r.qdot;
  }
  for (int j = 0; j < model.num_joints(); ++j) {
    EXPECT_GE(q[j], model.joint(j).lower - 1e-9) << model.joint(j).name;
    EXPECT_LE(q[j], model.joint(j).upper + 1e-9) << model.joint(j).name;
  }
}

}  // namespace
}  // namespace pointguard::robot_model
