// `pointguard run --realtime`: the threaded pipeline, a SIGINT mid-run, and the replay of a
// real-time run from its recorded target stream.
#include <gtest/gtest.h>


#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include <opencv2/videoio.hpp>

#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/replay.h"
#include "pointguard/app/record/summary.h"
#include "support/child_process.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;

const bool kRunReplay = RegisterRunReplay();

TEST(PipelineRealtime, SimRunsAt200HzAndReplaysBitForBitFromItsInputs) {
  ASSERT_TRUE(kRunReplay);
  pointguard::testing::ScratchDir dir;
  RunOptions o;
  o.source = SourceKind::kSim;
  o.input = "static";
  o.out = dir.File("run");
  o.realtime = true;
  o.duration_s = 2.0;
  o.no_dds = true;
  o.video = false;
  o.plots = false;
  std::ostringstream console;
  const nlohmann::json s = RunPipeline(o, console);
  EXPECT_EQ(s["loop"]["ticks"].get<std::int64_t>() + s["loop"]["skipped_periods"].get<std::int64_t>(), 400)
      << "2 s of 5 ms releases";
  EXPECT_TRUE(s["lateness_us"].contains("p99"));
  EXPECT_TRUE(s["realtime"].contains("sched_fifo"));
  EXPECT_GT(s["handoffs"].get<int>(), 0) << "perception results reached the control thread";
  std::ostringstream report;
  const int code = RunReplay({.run_dir = o.out, .check = true, .against = "", .out_dir = dir.File("replay")}, report);
  EXPECT_EQ(code, 0) << report.str();
}

// The CLI as a child process, stopped by SIGINT after a second of real time.
TEST(PipelineRealtime, SigintMidRunLeavesValidOutputs) {
  pointguard::testing::ScratchDir dir;
  ASSERT_TRUE(fs::exists(pointguard::testing::PointguardBinary())) << pointguard::testing::PointguardBinary();
  const std::string out = dir.File("run");
  const pid_t child = pointguard::testing::SpawnPointguard(
      {"run", "--sim", "static", "--realtime", "--no-dds", "--duration", "60", "--no-plots", "--out", out}, false);
  ASSERT_GE(child, 0);
  // Wait until the run is under way (its log has rows), then interrupt it.
  pointguard::testing::WaitForFileLargerThan(out + "/log.csv", 50'000, std::chrono::seconds(30),
                                             std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  int status = 0;
  ASSERT_TRUE(pointguard::testing::InterruptAndWait(child, status));
  ASSERT_TRUE(WIFEXITED(status)) << "the run must stop cleanly, not die of the signal";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const nlohmann::json s = ReadJsonFile(out + "/summary.json");
  EXPECT_TRUE(s["stopped_by_signal"].get<bool>());
  const LogTable log = ReadCsvLog(out + "/log.csv");
  EXPECT_EQ(static_cast<std::int64_t>(log.rows()), s["ticks"].get<std::int64_t>()) << "every tick is in the log";
  const LogTable targets = ReadCsvLog(out + "/targets.csv");
  EXPECT_GT(targets.rows(), 0u);
  cv::VideoCapture video(out + "/stereo.mp4");
  EXPECT_TRUE(video.isOpened()) << "the video is finalised on SIGINT";
}

// A lockstep run stopped by SIGINT replays the ticks it made (the check compared 1060 recorded
// rows with a full-length 2400-row replay and failed).
TEST(PipelineRealtime, LockstepRunStoppedBySigintReplaysTheTicksItMade) {
  ASSERT_TRUE(kRunReplay);
  pointguard::testing::ScratchDir dir;
  ASSERT_TRUE(fs::exists(pointguard::testing::PointguardBinary())) << pointguard::testing::PointguardBinary();
  const std::string out = dir.File("run");
  const pid_t child = pointguard::testing::SpawnPointguard(
      {"run", "--sim", "static", "--no-dds", "--duration", "600", "--no-plots", "--no-video", "--out", out}, true);
  ASSERT_GE(child, 0);
  pointguard::testing::WaitForFileLargerThan(out + "/log.csv", 100'000, std::chrono::seconds(60),
                                             std::chrono::milliseconds(50));
  int status = 0;
  ASSERT_TRUE(pointguard::testing::InterruptAndWait(child, status));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const nlohmann::json s = ReadJsonFile(out + "/summary.json");
  ASSERT_TRUE(s["stopped_by_signal"].get<bool>());
  const std::int64_t ticks = s["ticks"].get<std::int64_t>();
  EXPECT_LT(ticks, 120'000) << "stopped before the end of its 600 s";
  EXPECT_EQ(static_cast<std::int64_t>(ReadCsvLog(out + "/log.csv").rows()), ticks);
  std::ostringstream report;
  const int code = RunReplay({.run_dir = out, .check = true, .against = "", .out_dir = dir.File("replay")}, report);
  EXPECT_EQ(code, 0) << report.str();
  EXPECT_EQ(static_cast<std::int64_t>(ReadCsvLog(dir.File("replay") + "/log.csv").rows()), ticks)
      << "the replay stops where the run stopped";
}

}  // namespace
}  // namespace pointguard::app
