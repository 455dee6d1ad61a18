// Scenario files (robot_sim/scenario_file.h): the example file parses into the spec it
// describes and runs safely; every malformed field is rejected with the file, line, field and value.
#include <gtest/gtest.h>

#include <string>

#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/scenario_file.h"
#include "support/robot_files.h"

namespace pointguard::robot_sim {
namespace {

using ::pointguard::testing::Humanoid;

// The message of the ScenarioFileError that parsing `yaml` throws ("" when it parses).
std::string ScenarioErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "bad.yaml", Humanoid());
  } catch (const ScenarioFileError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, ExampleFileParsesIntoItsSpecAndRunsSafely) {
  const ScenarioSpec s = LoadScenarioFile(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/scenarios/example.yaml", Humanoid());
  EXPECT_EQ(s.name, "reach_across");
  EXPECT_DOUBLE_EQ(s.duration, 3.0);
  ASSERT_EQ(s.initial.size(), 2u);
  EXPECT_DOUBLE_EQ(s.initial.at("r_elbow"), -1.0);
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_EQ(s.events[0].hand, control::Hand::kRight);
  EXPECT_TRUE(s.events[0].p_W.isApprox(Eigen::Vector3d(0.30, 0.15, 0.90)));
  EXPECT_EQ(s.events[1].hand, control::Hand::kLeft);
  EXPECT_TRUE(s.events[2].gaze);
  EXPECT_FALSE(s.walk.has_value());
  EXPECT_FALSE(s.gaze_capsules);

  ScenarioRun run(Humanoid(), s, control::ControllerConfig::FromModel(Humanoid()));
  run.RunToEnd();
  EXPECT_EQ(run.metrics().penetrations, 0);
  EXPECT_EQ(run.metrics().joint_limit_violations, 0);
}

TEST(ScenarioFile, EveryFieldIsReadAndTheNameDefaultsToTheFileStem) {
  const ScenarioSpec s = ParseScenario(R"(duration: 2
events: []
walk: {distance: 0.6, step_length: 0.15, step_period: 0.7, step_height: 0.03, start_time: 0.2}
gaze_capsules: true
object: {hand: left, a: [0, -0.1, -0.12], b: [0, 0.1, -0.12], radius: 0.02}
gains: {alpha_ca: 2.5}
)", "dir/my_walk.yaml", Humanoid());
  EXPECT_EQ(s.name, "my_walk");
  ASSERT_TRUE(s.walk.has_value());
  EXPECT_DOUBLE_EQ(s.walk->distance, 0.6);
  EXPECT_DOUBLE_EQ(s.walk->step_period, 0.7);
  EXPECT_TRUE(s.gaze_capsules);
  ASSERT_TRUE(s.object.has_value());
  EXPECT_EQ(s.object->hand, control::Hand::kLeft);
  EXPECT_DOUBLE_EQ(s.object->capsule_L.radius, 0.02);
  EXPECT_DOUBLE_EQ(s.gains.at("alpha_ca"), 2.5);
}

TEST(ScenarioFile, MalformedFieldsNameTheFileLineFieldAndValue) {
  const std::string head = "duration: 2\n";
  const std::pair<std::string, std::string> cases[] = {
      {"events: []\n", "bad.yaml:1: duration: missing"},  // no duration at all
      {"duration: -1\nevents: []\n", "bad.yaml:1: duration: -1 s is not in (0, 3600]"},
      {"duration: 1e7\nevents: []\n", "bad.yaml:1: duration: 1e7 s is not in (0, 3600]"},
      {"duration: 2\nduration: 3\nevents: []\n", "bad.yaml:2: duration: given twice"},
      {head + "events: []\ngains: {k: 5, k: 6}\n", "bad.yaml:3: gains.k: given twice"},
      {head + "? [a, b]\n: 1\nevents: []\n", "bad.yaml:2: document: a key that is not a plain name"},
      {head + "events: []\nspeed: 3\n", "bad.yaml:3: speed: unknown field"},
      {head + "events:\n  - {t: 0, hand: middle, p_W: [0, 0, 1]}\n", "bad.yaml:3: events[0].hand: 'middle' is not 'right' or 'left'"},
      {head + "events:\n  - {t: 0, hand: right, p_W: [0, .nan, 1]}\n", "bad.yaml:3: events[0].p_W[1]: .nan is not finite"},
      {head + "events:\n  - {t: 0, hand: right, p_W: [0, 1]}\n", "bad.yaml:3: events[0].p_W: expected [x, y, z]"},
      {head + "events:\n  - {t: -1, hand: right, p_W: [0, 0, 1]}\n", "bad.yaml:3: events[0].t: -1 is negative"},
      {head + "events:\n  - {t: 50, hand: right, p_W: [0, 0, 1]}\n", "bad.yaml:3: events[0].t: 50 s is after the scenario's end (duration 2 s)"},
      {head + "events:\n  - {t: 0, hand: right}\n", "events[0].p_W: missing"},
      {head + "events: []\ninitial: {r_elbo: -1}\n", "bad.yaml:3: initial.r_elbo: 'r_elbo' is not a joint"},
      {head + "events: []\ninitial: {r_elbow: 1.0}\n", "bad.yaml:3: initial.r_elbow: 1.0 is outside the joint's limits [-2.5, 0]"},
      {head + "events: []\ngains: {alpha_cb: 1}\n", "bad.yaml:3: gains.alpha_cb: 'alpha_cb' is not a controller gain"},
      {head + "events: []\nwalk: {step_length: 0}\n", "bad.yaml:3: walk.step_length: 0 is not positive"},
      {head + "events: []\nobject: {hand: right, a: [0, 0, 0], b: [0, 0, 0.1], radius: 0}\n", "object.radius: 0 is not positive"},
      {head + "events: []\nobject: {hand: right, a: [0, 0, 0], b: [0, 0, 0.1], radius: 5}\n", "object.radius: 5 m is more than 0.3 m"},
      {head + "events: []\ngaze_capsules: maybe\n", "bad.yaml:3: gaze_capsules: 'maybe' is not true or false"},
      {head + "events: [\n", "bad.yaml:3: not valid YAML"},
  };
  for (const auto& [yaml, expected] : cases) {
    const std::string error = ScenarioErrorOf(yaml);
    EXPECT_NE(error.find(expected), std::string::npos) << "for\n" << yaml << "expected '" << expected << "', got '" << error << "'";
  }
}

TEST(ScenarioFile, AMissingFileIsAClearError) {
  try {
    LoadScenarioFile("/no/such/dir/scenario.yaml", Humanoid());
    FAIL() << "a missing file must throw";
  } catch (const ScenarioFileError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario file '/no/such/dir/scenario.yaml': does not exist"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pointguard::robot_sim
