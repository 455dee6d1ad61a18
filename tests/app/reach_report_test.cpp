// `pointguard reach`'s files: two runs with one seed write identical summaries and trials, and
// the summary's counts agree with trials.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "pointguard/app/reach_report.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ReachReport, TwoRunsWithOneSeedWriteIdenticalFiles) {
  const control::RobotModel model = robot_sim::LoadRobotModel(robot_sim::DefaultRobotModelPath());
  const control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  ReachOptions options;
  options.goals = 4;
  options.seed = 3;
  options.modes = {control::AvoidanceMode::kPaper, control::AvoidanceMode::kMultiPair};
  options.plots = false;
  const testing::ScratchDir dir;
  const nlohmann::json a = RunReachBenchmark(model, config, options, (dir.path() / "a").string());
  const nlohmann::json b = RunReachBenchmark(model, config, options, (dir.path() / "b").string());
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_EQ(Slurp(dir.path() / "a/summary.json"), Slurp(dir.path() / "b/summary.json"));
  EXPECT_EQ(Slurp(dir.path() / "a/trials.csv"), Slurp(dir.path() / "b/trials.csv"));

  EXPECT_EQ(a["goals"], 4);
  EXPECT_EQ(a["mode"], "paper") << "the first listed mode is the top level";
  EXPECT_EQ(a["free"]["goals"], 2);
  EXPECT_EQ(a["near_body"]["goals"], 2);
  ASSERT_TRUE(a["modes"].contains("multi-pair"));
  // One row per trial and mode, after the header.
  const std::string csv = Slurp(dir.path() / "a/trials.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 4);
  int reached_rows = 0;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (line.starts_with("paper,") && line.find(",1,reached,") != std::string::npos) ++reached_rows;
  }
  EXPECT_EQ(reached_rows, a["free"]["reached"].get<int>() + a["near_body"]["reached"].get<int>());
}

}  // namespace
}  // namespace pointguard::app
