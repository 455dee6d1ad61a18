// Every bad robot file names the file, the field and the value, and nothing is half-loaded.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "support/scratch_dir.h"
#include "talos_fixture.h"

namespace pointguard::robot_model {
namespace {

std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// TALOS's robot file with absolute paths, one substitution applied, written to the scratch dir.
std::filesystem::path Variant(const pointguard::testing::ScratchDir& dir, const std::string& from, const std::string& to) {
  std::string text = Read(testing::TalosFile());
  const std::string talos = testing::TalosDir().string();
  text = std::regex_replace(text, std::regex("urdf: example"), "urdf: " + talos + "/example");
  text = std::regex_replace(text, std::regex("srdf: example"), "srdf: " + talos + "/example");
  text = std::regex_replace(text, std::regex("package_paths: \\[\\.\\]"), "package_paths: [" + talos + "]");
  if (!from.empty()) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "the fixture lost '" << from << "'";
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  return dir.Write("robot.yaml", text);
}

// Imports and expects a RobotFileError mentioning every fragment.
void ExpectError(const std::filesystem::path& file, std::initializer_list<std::string> fragments) {
  try {
    ImportRobot(file);
    ADD_FAILURE() << "expected a RobotFileError";
  } catch (const RobotFileError& e) {
    const std::string message = e.what();
    for (const std::string& f : fragments) EXPECT_NE(message.find(f), std::string::npos) << "'" << f << "' not in: " << message;
  }
}

TEST(BadRobotFile, TheUnchangedVariantImports) {
  pointguard::testing::ScratchDir dir;
  EXPECT_NO_THROW(ImportRobot(Variant(dir, "", "")));
}

TEST(BadRobotFile, UnknownLinkNamesFieldAndValue) {
  pointguard::testing::ScratchDir dir;
  ExpectError(Variant(dir, "link: arm_right_7_link", "link: arm_right_9_link"),
              {"robot.yaml:", "hands.right.link", "'arm_right_9_link'", "talos_reduced.urdf"});
}

TEST(BadRobotFile, UnknownJointNamesFieldAndValue) {
  pointguard::testing::ScratchDir dir;
  ExpectError(Variant(dir, "leg_left_3_joint,", "leg_left_33_joint,"), {"robot.yaml:", "locked_joints[2]", "'leg_left_33_joint'"});
  ExpectError(Variant(dir, "[head_1_joint, head_2_joint]", "[head_1_joint, neck_joint]"), {"gaze_joints[1]", "'neck_joint'"});
}

TEST(BadRobotFile, HandLinkNotOnAMovableChainFromB) {
  pointguard::testing::ScratchDir dir;
  // A foot: every joint above it is locked.
  ExpectError(Variant(dir, "link: arm_left_7_link", "link: leg_left_6_link"), {"hands.left.link", "'leg_left_6_link'", "chain from B"});
}

TEST(BadRobotFile, LockedAvoidanceJoint) {
  pointguard::testing::ScratchDir dir;
  ExpectError(Variant(dir, "gripper_right_joint]", "gripper_right_joint, arm_right_2_joint]"),
              {"hands.right.avoidance_joints[1]", "'arm_right_2_joint'", "locked"});
}

TEST(BadRobotFile, AvoidanceJointOffTheHandsChain) {
  pointguard::testing::ScratchDir dir;
  ExpectError(Variant(dir, "avoidance_joints: [arm_left_1_joint,", "avoidance_joints: [arm_right_1_joint,"),
              {"hands.left.avoidance_joints[0]", "'arm_right_1_joint'", "not on the chain"});
}

TEST(BadRobotFile, BadPackagePathAndMissingMesh) {
  pointguard::testing::ScratchDir dir;
  const std::string talos = testing::TalosDir().string();
  {
    const auto file = Variant(dir, "", "");
    std::string text = Read(file);
    text = std::regex_replace(text, std::regex("package_paths: \\[[^\\]]*\\]"), "package_paths: [/no/such/root]");
    dir.Write("robot.yaml", text);
    ExpectError(file, {"robot.yaml:", "package_paths", "/no/such/root/example-robot-data", "base_link", "package://example-robot-data"});
  }
  {
    // A copy of the robot whose URDF names a mesh that is not there.
    std::string urdf = Read(testing::TalosUrdf());
    urdf = std::regex_replace(urdf, std::regex("torso_2_collision\\.STL"), "torso_2_missing.STL");
    dir.Write("talos_missing.urdf", urdf);
    const auto file = Variant(dir, "", "");
    std::string text = Read(file);
    text = std::regex_replace(text, std::regex("urdf: [^\\n]*"), "urdf: talos_missing.urdf");
    dir.Write("robot.yaml", text);
    ExpectError(file, {"robot.yaml", "torso_2_link", "torso_2_missing.STL", "not found"});
  }
}

TEST(BadRobotFile, SyntaxTypeAndMissingFields) {
  pointguard::testing::ScratchDir dir;
  ExpectError(Variant(dir, "baseline: 0.12", "baseline: wide"), {"robot.yaml:", "camera.baseline", "'wide'"});
  ExpectError(Variant(dir, "baseline: 0.12", "baseline: 0"), {"camera.baseline", "not positive"});
  ExpectError(Variant(dir, "rest: half_sitting", "rest: kneeling"), {"rest", "'kneeling'", "half_sitting"});
  ExpectError(Variant(dir, "torso_links:", "torso_link:"), {"torso_link", "unknown field"});
  ExpectError(Variant(dir, "urdf: ", "urdf_file: "), {"urdf_file", "unknown field"});
  ExpectError(dir.Write("missing.yaml", "hands: {}\n"), {"missing.yaml", "urdf", "missing"});
  ExpectError(dir / "absent.yaml", {"absent.yaml", "cannot open"});
}

TEST(BadRobotFile, RestJointsNamesFieldAndValue) {
  pointguard::testing::ScratchDir dir;
  ExpectError(Variant(dir, "arm_left_2_joint: 0.4", "arm_left_22_joint: 0.4"), {"robot.yaml:", "rest_joints.arm_left_22_joint", "'arm_left_22_joint'"});
  ExpectError(Variant(dir, "arm_left_2_joint: 0.4", "arm_left_2_joint: open"), {"robot.yaml:", "rest_joints.arm_left_2_joint", "'open'"});
  ExpectError(Variant(dir, "rest_joints: {arm_left_2_joint: 0.4, arm_right_2_joint: -0.4}", "rest_joints: [0.4]"),
              {"robot.yaml:", "rest_joints", "expected a map"});
}

TEST(BadRobotFile, NotAUrdf) {
  pointguard::testing::ScratchDir dir;
  dir.Write("broken.urdf", "<robot name='x'><link name='a'/><joint name='j' type='revolute'></robot>");
  const auto file = Variant(dir, "", "");
  std::string text = Read(file);
  text = std::regex_replace(text, std::regex("urdf: [^\\n]*"), "urdf: broken.urdf");
  dir.Write("robot.yaml", text);
  ExpectError(file, {"robot.yaml", "urdf", "broken.urdf", "not a valid URDF"});
}

}  // namespace
}  // namespace pointguard::robot_model
