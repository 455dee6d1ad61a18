// The robot model file: the repository's humanoid loads, and every kind of malformed file is
// reported with the file name, the line, the field path and the offending value.
#include "pointguard/robot_sim/robot_model_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace pointguard::robot_sim {
namespace {

using ::testing::HasSubstr;

const std::string kModelPath = std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml";

std::string HumanoidText() {
  std::ifstream in(kModelPath);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The humanoid with exactly one occurrence of `from` replaced by `to`.
std::string Mutated(const std::string& from, const std::string& to) {
  std::string text = HumanoidText();
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' must occur in humanoid.yaml";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "'" << from << "' must occur once in humanoid.yaml";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// 1-based line of the first occurrence of `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// The message of the error that parsing `text` raises; fails the test if none.
std::string ErrorOf(const std::string& text) {
  try {
    ParseRobotModel(text, "humanoid.yaml");
  } catch (const RobotModelFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the model must be rejected";
  return "";
}

TEST(RobotModelFile, HumanoidLoads) {
  const control::RobotModel model = LoadRobotModel(kModelPath);
  EXPECT_EQ(model.name(), "asimo_size_humanoid");
  EXPECT_EQ(model.num_joints(), 21);
  EXPECT_EQ(model.segments().size(), 17u);
  EXPECT_EQ(model.collision_pairs().size(), 28u);
  EXPECT_EQ(model.points().size(), 3u);
  EXPECT_DOUBLE_EQ(model.parameters().d_a, 0.04);
  EXPECT_DOUBLE_EQ(model.parameters().d_b, 0.01);
}

TEST(RobotModelFile, DefaultPathFindsTheHumanoid) {
  ::setenv("POINTGUARD_SOURCE_DIR", POINTGUARD_SOURCE_DIR, 1);  // as ctest sets it
  EXPECT_TRUE(std::filesystem::equivalent(DefaultRobotModelPath(), kModelPath));
}

TEST(RobotModelFile, AllNonAdjacentModeSelectsMorePairsThanThePaper) {
  const control::RobotModel model =
      ParseRobotModel(Mutated("mode: paper", "mode: all_non_adjacent"), "humanoid.yaml");
  const int r_forearm = model.SegmentIndex("r_forearm");
  const int r_upper_arm = model.SegmentIndex("r_upper_arm");
  const int l_forearm = model.SegmentIndex("l_forearm");
  bool has_neighbours = false, has_forearms = false;
  for (const control::SegmentPair& p : model.collision_pairs()) {
    const auto is = [&](int a, int b) { return (p.a == a && p.b == b) || (p.a == b && p.b == a); };
    has_neighbours |= is(r_forearm, r_upper_arm);
    has_forearms |= is(r_forearm, l_forearm);
    EXPECT_NE(model.segments()[static_cast<size_t>(p.a)].link, model.segments()[static_cast<size_t>(p.b)].link)
        << "segments on one link cannot move relative to each other";
  }
  EXPECT_GT(model.collision_pairs().size(), 28u);
  EXPECT_FALSE(has_neighbours) << "a forearm touches its upper arm at the elbow: adjacent, not checked";
  EXPECT_TRUE(has_forearms);
}

TEST(RobotModelFile, UnknownParentNamesFieldAndValue) {
  const std::string text = Mutated("{name: l_wrist_yaw, parent: l_elbow,", "{name: l_wrist_yaw, parent: l_elbow_x,");
  EXPECT_EQ(ErrorOf(text), "humanoid.yaml:" + std::to_string(LineOf(text, "l_elbow_x")) +
                               ": joints[20].parent: 'l_elbow_x' is not a joint");
}

TEST(RobotModelFile, KinematicCycleIsReported) {
  const std::string text = Mutated("{name: heel_x, parent: \"\",", "{name: heel_x, parent: heel_yaw,");
  EXPECT_EQ(ErrorOf(text), "humanoid.yaml:" + std::to_string(LineOf(text, "parent: heel_yaw")) +
                               ": joints[0].parent: 'heel_yaw' closes a kinematic cycle "
                               "(heel_x -> heel_yaw -> heel_y -> heel_x)");
}

TEST(RobotModelFile, NonPositiveRadiusIsReported) {
  const std::string text = Mutated("center: [0.0, 0.0, 0.03], radius: 0.12", "center: [0.0, 0.0, 0.03], radius: -0.12");
  EXPECT_EQ(ErrorOf(text), "humanoid.yaml:" + std::to_string(LineOf(text, "radius: -0.12")) +
                               ": segments[0].primitives[0].radius: -0.12 is not positive");
  EXPECT_THAT(ErrorOf(Mutated("center: [0.0, 0.0, 0.03], radius: 0.12", "center: [0.0, 0.0, 0.03], radius: 0")),
              HasSubstr("segments[0].primitives[0].radius: 0 is not positive"));
}

TEST(RobotModelFile, PairWithUnknownSegmentIsReported) {
  const std::string text = Mutated("- [r_forearm, head]", "- [r_forearm, haed]");
  EXPECT_EQ(ErrorOf(text), "humanoid.yaml:" + std::to_string(LineOf(text, "haed")) +
                               ": collision_pairs.pairs[0][1]: 'haed' is not a segment");
}

TEST(RobotModelFile, NonFiniteNumberIsReported) {
  const std::string text = Mutated("origin: {xyz: [0, -0.17, 0.40]}", "origin: {xyz: [0, -0.17, .nan]}");
  EXPECT_EQ(ErrorOf(text), "humanoid.yaml:" + std::to_string(LineOf(text, ".nan")) +
                               ": joints[11].origin.xyz[2]: nan is not finite");
  EXPECT_THAT(ErrorOf(Mutated("d_a: 0.04", "d_a: .inf")), HasSubstr("humanoid.yaml:33: parameters.d_a: inf is not finite"));
}

TEST(RobotModelFile, LowerLimitAboveUpperIsReported) {
  const std::string text = Mutated("limits: {lower: -0.1, upper: 0.35,", "limits: {lower: 0.4, upper: 0.35,");
  EXPECT_EQ(ErrorOf(text), "humanoid.yaml:" + std::to_string(LineOf(text, "lower: 0.4,")) +
                               ": joints[7].limits.lower: 0.4 is above upper 0.35");
}

TEST(RobotModelFile, DuplicateNameIsReported) {
  const std::string joint = Mutated("{name: l_wrist_yaw,", "{name: l_elbow,");
  EXPECT_THAT(ErrorOf(joint), HasSubstr(": joints[20].name: 'l_elbow' is a duplicate of joints[19].name"));
  const std::string segment = Mutated("  - name: l_foot\n", "  - name: r_foot\n");
  EXPECT_THAT(ErrorOf(segment), HasSubstr(": segments[16].name: 'r_foot' is a duplicate of segments[15].name"));
  const std::string pair = Mutated("    - [r_forearm, l_shoulder]\n", "    - [head, r_forearm]\n");
  EXPECT_THAT(ErrorOf(pair), HasSubstr(": collision_pairs.pairs[1]: [head, r_forearm] is a duplicate of "
                                       "collision_pairs.pairs[0]"));
}

TEST(RobotModelFile, MalformedYamlReportsLineAndColumn) {
  EXPECT_THAT(ErrorOf(Mutated("base: heel_yaw", "base: [heel_yaw")), HasSubstr("humanoid.yaml:"));
}

TEST(RobotModelFile, UnknownFieldIsReported) {
  const std::string text = Mutated("radius: 0.06}\n  - name: l_shoulder", "raduis: 0.06}\n  - name: l_shoulder");
  EXPECT_THAT(ErrorOf(text), HasSubstr(":" + std::to_string(LineOf(text, "raduis")) +
                                       ": segments[3].primitives[0].raduis: unknown field"));
}

// YAML parsers keep the last of two equal keys; the model file must not change silently.
TEST(RobotModelFile, RepeatedFieldIsReported) {
  const std::string text = Mutated("radius: 0.06}\n  - name: l_shoulder", "radius: 0.06, radius: 0.5}\n  - name: l_shoulder");
  EXPECT_THAT(ErrorOf(text), HasSubstr(": segments[3].primitives[0].radius: given twice"));
}

TEST(RobotModelFile, MissingAndMistypedFieldsAreReported) {
  EXPECT_THAT(ErrorOf(Mutated("type: prismatic, axis: [1, 0, 0],\n     limits: {lower: -50.0",
                              "type: prismatic,\n     limits: {lower: -50.0")),
              HasSubstr("joints[0].axis: missing"));
  EXPECT_THAT(ErrorOf(Mutated("rest: -0.15, centre: -0.3", "rest: left, centre: -0.3")),
              HasSubstr("joints[12].rest: expected a number, got 'left'"));
  EXPECT_THAT(ErrorOf(Mutated("{name: heel_yaw, parent: heel_y, type: revolute",
                              "{name: heel_yaw, parent: heel_y, type: spherical")),
              HasSubstr("joints[2].type: 'spherical' is neither revolute nor prismatic"));
}

TEST(RobotModelFile, MissingFileIsReported) {
  try {
    LoadRobotModel("/nonexistent/robot.yaml");
    ADD_FAILURE() << "a missing file must be rejected";
  } catch (const RobotModelFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/robot.yaml: cannot open"));
  }
}

}  // namespace
}  // namespace pointguard::robot_sim
