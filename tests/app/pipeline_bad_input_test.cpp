// `pointguard run` refuses bad set-up before anything runs, naming the file and the field,
// and a --config file wins over the parameters the pipeline derives (pointing.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pointguard/app/pipeline/run_pipeline.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;

RunOptions ShortSim(const std::string& out, const std::string& config_file) {
  RunOptions o;
  o.source = SourceKind::kSim;
  o.input = "static";
  o.out = out;
  o.duration_s = 0.2;
  o.no_dds = true;
  o.video = false;
  o.plots = false;
  o.config_file = config_file;
  return o;
}

std::string ErrorOf(const RunOptions& o) {
  std::ostringstream console;
  try {
    RunPipeline(o, console);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PipelineBadInput, MissingConfigFileIsNamedAndNothingRuns) {
  pointguard::testing::ScratchDir dir;
  const RunOptions o = ShortSim(dir.File("out"), dir.File("absent.yaml"));
  EXPECT_EQ(ErrorOf(o), dir.File("absent.yaml") + ": the config file does not exist");
  EXPECT_FALSE(fs::exists(dir.File("out/log.csv")));
}

// An ifstream opens a directory and reads nothing: the run used to go on without the config.
TEST(PipelineBadInput, ADirectoryAsConfigFileIsNamedAndNothingRuns) {
  pointguard::testing::ScratchDir dir;
  fs::create_directories(dir.File("configs"));
  const RunOptions o = ShortSim(dir.File("out"), dir.File("configs"));
  EXPECT_EQ(ErrorOf(o), dir.File("configs") + ": is not a file (a config is one YAML file)");
  EXPECT_FALSE(fs::exists(dir.File("out/log.csv")));
}

TEST(PipelineBadInput, CorruptConfigFileNamesTheFileAndNothingRuns) {
  pointguard::testing::ScratchDir dir;
  std::ofstream(dir.File("corrupt.yaml")) << "controller: {d_a: 0.04\nsim: [\n";
  const std::string error = ErrorOf(ShortSim(dir.File("out"), dir.File("corrupt.yaml")));
  EXPECT_EQ(error.rfind(dir.File("corrupt.yaml"), 0), 0u) << "the message must start with the file: " << error;
  EXPECT_FALSE(fs::exists(dir.File("out/log.csv")));
}

TEST(PipelineBadInput, UnknownConfigFieldIsNamed) {
  pointguard::testing::ScratchDir dir;
  std::ofstream(dir.File("unknown.yaml")) << "controller:\n  gaze_radious: 0.05\n";
  const std::string error = ErrorOf(ShortSim(dir.File("out"), dir.File("unknown.yaml")));
  EXPECT_NE(error.find("gaze_radious"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir.File("out/log.csv")));
}

TEST(PipelineBadInput, ConfigFileWinsOverTheDerivedPointingParameters) {
  pointguard::testing::ScratchDir dir;
  std::ofstream(dir.File("capsule.yaml")) << "controller:\n  gaze_radius: 0.05\n  grasp_radius: 0.15\n";
  std::ostringstream console;
  const nlohmann::json with_file = RunPipeline(ShortSim(dir.File("a"), dir.File("capsule.yaml")), console);
  EXPECT_EQ(with_file["params"]["gaze_radius"], 0.05);
  EXPECT_EQ(with_file["params"]["grasp_radius"], 0.15);
  EXPECT_EQ(with_file["params"]["torso_rotation_mobility"], 0.0) << "fields the file leaves alone keep the derived value";
  const nlohmann::json derived = RunPipeline(ShortSim(dir.File("b"), ""), console);
  EXPECT_GT(derived["params"]["gaze_radius"].get<double>(), 0.07) << "the printed 8 cm tag's half-diagonal and more";
  EXPECT_EQ(derived["params"]["grasp_radius"], 0.0);
}

}  // namespace
}  // namespace pointguard::app
