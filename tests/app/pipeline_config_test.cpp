// The --config file of `pointguard run`: overrides applied by name, and every bad file,
// field or value reported with the file, the field path and the value.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "pointguard/app/pipeline/run_config.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

std::string ErrorOf(const std::string& yaml) {
  RunConfig config;
  try {
    ApplyRunConfigText(yaml, "run.yaml", config);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PipelineConfig, OverridesControllerPerceptionDdsAndSimByName) {
  RunConfig config;
  ApplyRunConfigText(R"(
controller: {d_a: 0.05, task_gain: 6, mode: paper, safety_filter: false}
perception: {latency_ms: 80, rate_hz: 15, lost_policy: return_to_rest, roi_tracking: false, lost_after_s: 0.8}
dds: {enabled: false, domain_id: 7}
sim: {duration_s: 3, seed: 4, walk: true, occlusion_avoidance: off}
)", "run.yaml", config);
  EXPECT_EQ(config.controller.d_a, 0.05);
  EXPECT_EQ(config.controller.task_gain, 6.0);
  EXPECT_EQ(config.controller.mode, control::AvoidanceMode::kPaper);
  EXPECT_FALSE(config.controller.safety_filter);
  EXPECT_DOUBLE_EQ(config.perception_latency_s, 0.08);
  EXPECT_EQ(config.perception_rate_hz, 15.0);
  EXPECT_EQ(config.lost_policy, LostTargetPolicy::kReturnToRest);
  EXPECT_FALSE(config.perception.roi_tracking);
  EXPECT_EQ(config.perception.tracking.lost_after_s, 0.8);
  EXPECT_FALSE(config.dds.enabled);
  EXPECT_EQ(config.dds.domain_id, 7u);
  EXPECT_EQ(config.sim.duration_s, 3.0);
  EXPECT_EQ(config.sim.seed, 4u);
  EXPECT_TRUE(config.sim.walk);
  EXPECT_FALSE(config.sim.occlusion_avoidance);
}

TEST(PipelineConfig, EmptyFileOverridesNothing) {
  RunConfig config;
  const double d_a = config.controller.d_a;
  ApplyRunConfigText("", "run.yaml", config);
  EXPECT_EQ(config.controller.d_a, d_a);
}

TEST(PipelineConfig, BadValuesNameFileFieldAndValue) {
  EXPECT_EQ(ErrorOf("controller: {d_a: abc}"), "run.yaml: controller.d_a: 'abc' is not a number");
  EXPECT_EQ(ErrorOf("controller: {no_such_gain: 1}"), "run.yaml: controller.no_such_gain: unknown field");
  EXPECT_EQ(ErrorOf("controller: {mode: fastest}"), "run.yaml: controller.mode: 'fastest' is not 'paper', 'multi-pair' or 'qp'");
  EXPECT_EQ(ErrorOf("perception: {latency_ms: -5}"), "run.yaml: perception.latency_ms: -5 ms is not in [0, 1000]");
  EXPECT_EQ(ErrorOf("dds: {enabled: maybe}"), "run.yaml: dds.enabled: 'maybe' is not true or false");
  EXPECT_EQ(ErrorOf("sim: {duration_s: 0}"), "run.yaml: sim.duration_s: 0 s is not in (0, 3600]");
  EXPECT_EQ(ErrorOf("robot: {}"), "run.yaml: robot: unknown section (known: controller, perception, dds, sim)");
  EXPECT_EQ(ErrorOf("controller: 3"), "run.yaml: controller: '3' is not a mapping");
  EXPECT_EQ(ErrorOf("perception: {lost_policy: forget}").rfind("run.yaml: perception.lost_policy: ", 0), 0u)
      << ErrorOf("perception: {lost_policy: forget}");
}

// A YAML parser keeps the last of two equal keys: here that is an error, not a silent override.
TEST(PipelineConfig, RepeatedFieldsSectionsAndComplexKeysAreErrors) {
  EXPECT_EQ(ErrorOf("controller: {d_a: 0.05, d_a: 0.06}"), "run.yaml: controller.d_a: given twice");
  EXPECT_EQ(ErrorOf("sim: {seed: 1}\nsim: {seed: 2}\n"), "run.yaml: sim: section given twice");
  EXPECT_EQ(ErrorOf("? [a, b]\n: 1\n"), "run.yaml:1: a key that is not a plain name");
  EXPECT_EQ(ErrorOf("controller:\n  ? [a, b]\n  : 1\n"), "run.yaml:2: controller: a key that is not a plain name");
}

TEST(PipelineConfig, InconsistentControllerValuesReportTheValidatorsField) {
  const std::string error = ErrorOf("controller: {d_a: 0.005, d_b: 0.01}");
  EXPECT_NE(error.find("run.yaml: controller: "), std::string::npos) << error;
  EXPECT_NE(error.find("d_a"), std::string::npos) << error;
}

TEST(PipelineConfig, CorruptYamlNamesTheFileAndLine) {
  const std::string error = ErrorOf("controller:\n  d_a: [0.04\n");
  EXPECT_EQ(error.rfind("run.yaml:", 0), 0u) << error;
  EXPECT_NE(error.find("YAML syntax error"), std::string::npos) << error;
}

TEST(PipelineConfig, MissingFileIsNamed) {
  RunConfig config;
  pointguard::testing::ScratchDir dir;
  const std::string path = dir.File("absent.yaml");
  try {
    ApplyRunConfigFile(path, config);
    FAIL() << "expected an error for a missing config file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": the config file does not exist");
  }
  try {
    ApplyRunConfigFile(dir.path(), config);
    FAIL() << "a directory is not a config file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), dir.path().string() + ": is not a file (a config is one YAML file)");
  }
}

}  // namespace
}  // namespace pointguard::app
