// `pointguard run` end to end, in lockstep: determinism, the outputs and their contents,
// datasets and recorded camera inputs, bad inputs and a perception stall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/calibration/sensor_yaml.h"
#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/log_compare.h"
#include "pointguard/app/record/replay.h"
#include "pointguard/app/record/summary.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

RunOptions SimRun(const std::string& out, double duration_s) {
  RunOptions o;
  o.source = SourceKind::kSim;
  o.input = "arc";
  o.out = out;
  o.duration_s = duration_s;
  o.no_dds = true;
  o.video = false;
  o.plots = false;
  return o;
}

// `run --dataset DIR` without DDS, video or plots.
RunOptions DatasetRun(const std::string& dataset, const std::string& out) {
  RunOptions o;
  o.source = SourceKind::kDataset;
  o.input = dataset;
  o.out = out;
  o.no_dds = true;
  o.video = false;
  o.plots = false;
  return o;
}

// A small generated dataset (the generator is deterministic), shared by the tests below.
// ctest runs each test as its own process, in parallel: each generates into a directory of
// its own and renames it into place, so the shared path only ever holds a whole dataset.
const fs::path& SmallDataset() {
  static const fs::path dir = [] {
    const fs::path path = fs::path(POINTGUARD_BINARY_DIR) / "test-scratch" / "pipeline-dataset-static-3s";
    if (!fs::exists(path)) {
      const fs::path mine = path.string() + ".partial." + std::to_string(::getpid());
      fs::remove_all(mine);
      GenerateOptions g;
      g.scenario = "static";
      g.out = mine;
      g.duration_s = 3.0;
      GenerateDataset(g);
      std::error_code lost_the_race;  // another process renamed its whole copy first
      fs::rename(mine, path, lost_the_race);
      if (lost_the_race) fs::remove_all(mine);
    }
    return path;
  }();
  return dir;
}

// One unreadable frame is dropped with a warning and the run goes on; a dataset none of whose
// frames can be used (here: every image is 640x480, cam0/sensor.yaml says 320x240) fails,
// and keeps what it wrote.
TEST(PipelineRun, ADatasetWithNoUsableFrameFailsAndKeepsItsOutputs) {
  pointguard::testing::ScratchDir dir;
  const fs::path dataset = dir.File("mismatched");
  fs::copy(SmallDataset(), dataset, fs::copy_options::recursive);
  const fs::path sensor = dataset / "mav0" / "cam0" / "sensor.yaml";
  std::ifstream in(sensor);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::size_t at = yaml.find("resolution: [640, 480]");
  ASSERT_NE(at, std::string::npos) << yaml;
  yaml.replace(at, 22, "resolution: [320, 240]");
  std::ofstream(sensor) << yaml;
  std::ostringstream console;
  try {
    RunPipeline(DatasetRun(dataset.string(), dir.File("out")), console);
    FAIL() << "a run that used no frame must fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dataset.string() + ": none of its 30 frames could be used"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(dir.File("out/summary.json")));
  EXPECT_TRUE(fs::exists(dir.File("out/log.csv")));
}

// An hour between two frames made a 3600 s run and a 1 GB log: refused, naming the line;
// --duration ending before the gap runs.
TEST(PipelineRun, AnHourGapBetweenFramesIsRefusedNamingTheLine) {
  pointguard::testing::ScratchDir dir;
  const fs::path dataset = dir.File("gap");
  fs::copy(SmallDataset(), dataset, fs::copy_options::recursive);
  for (const char* camera : {"cam0", "cam1"}) {
    const fs::path csv = dataset / "mav0" / camera / "data.csv";
    std::string text = ReadFile(csv);
    const std::size_t last = text.rfind('\n', text.size() - 2) + 1;  // the last row
    const std::size_t comma = text.find(',', last);
    const std::int64_t t_ns = std::stoll(text.substr(last, comma - last));
    text.replace(last, comma - last, std::to_string(t_ns + 3'600'000'000'000LL));
    std::ofstream(csv, std::ios::binary | std::ios::trunc) << text;
  }
  std::ostringstream console;
  try {
    RunPipeline(DatasetRun(dataset.string(), dir.File("out")), console);
    FAIL() << "a run through an hour without frames must be refused";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dataset / "mav0" / "cam0" / "data.csv").string() + ":31: timestamp "), std::string::npos) << what;
    EXPECT_NE(what.find(" s after the previous frame (line 30), over 10 s"), std::string::npos) << what;
    EXPECT_NE(what.find("--duration"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir.File("out/log.csv"))) << "refused before the run starts";
  RunOptions before_the_gap = DatasetRun(dataset.string(), dir.File("short"));
  before_the_gap.duration_s = 1.0;
  EXPECT_NO_THROW(RunPipeline(before_the_gap, console));
}

// A dataset given relative to the working directory was looked up from the replay's working
// directory, and the error blamed --dataset.
TEST(PipelineRun, ReplayFromAnotherWorkingDirectoryFindsTheDataset) {
  const std::vector<std::string> kinds = ReplayKinds();
  if (std::find(kinds.begin(), kinds.end(), "run") == kinds.end()) RegisterRunReplay();
  pointguard::testing::ScratchDir dir;
  fs::copy(SmallDataset(), dir.File("ds"), fs::copy_options::recursive);
  fs::create_directories(dir.File("elsewhere"));
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  RunOptions o = DatasetRun("ds", "run");
  o.duration_s = 0.5;
  std::ostringstream console;
  RunPipeline(o, console);
  fs::current_path(dir.File("elsewhere"));
  std::ostringstream report;
  const int code = RunReplay({.run_dir = dir.File("run"), .check = true, .against = "", .out_dir = dir.File("replay")}, report);
  EXPECT_EQ(code, 0) << report.str();
  fs::rename(dir.File("ds"), dir.File("moved"));
  try {
    RunReplay({.run_dir = dir.File("run"), .check = true, .against = "", .out_dir = dir.File("replay2")}, report);
    ADD_FAILURE() << "a dataset that is gone must be named";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json: run.input: the recorded dataset 'ds' is not a directory (tried ds, " +
                                         dir.File("ds")), std::string::npos) << e.what();
  }
  fs::current_path(cwd);
}

// A run into the folder of an earlier one replaces its outputs: none of the old summary, plots
// or video is left beside the new log, also when this run writes no plots or video.
TEST(PipelineRun, ARunIntoAnEarlierRunsFolderLeavesNoneOfItsOutputs) {
  pointguard::testing::ScratchDir dir;
  fs::create_directories(dir.File("out"));
  for (const char* old : {"summary.json", "fig7.png", "targets.png", "hand_error.png", "stereo.mp4", "notes.txt"}) {
    std::ofstream(dir.File(std::string("out/") + old)) << "from an earlier run";
  }
  std::ostringstream console;
  RunPipeline(SimRun(dir.File("out"), 0.2), console);  // no plots, no video
  for (const char* old : {"fig7.png", "targets.png", "hand_error.png", "stereo.mp4"}) {
    EXPECT_FALSE(fs::exists(dir.File(std::string("out/") + old))) << old;
  }
  std::ifstream summary(dir.File("out/summary.json"));
  std::stringstream text;
  text << summary.rdbuf();
  EXPECT_EQ(text.str().find("from an earlier run"), std::string::npos) << "summary.json is this run's";
  EXPECT_TRUE(fs::exists(dir.File("out/notes.txt"))) << "a file a run does not write is the user's";
}

TEST(PipelineRun, SimLockstepIsBitIdenticalAndWritesEveryOutput) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream console;
  RunOptions a = SimRun(dir.File("a"), 1.5);
  a.video = true;
  a.plots = true;
  const nlohmann::json summary = RunPipeline(a, console);
  RunPipeline(SimRun(dir.File("b"), 1.5), console);
  EXPECT_EQ(ReadFile(dir.File("a/log.csv")), ReadFile(dir.File("b/log.csv"))) << "lockstep logs must be identical";
  EXPECT_EQ(ReadFile(dir.File("a/targets.csv")), ReadFile(dir.File("b/targets.csv")));
  for (const char* file : {"log.csv", "targets.csv", "inputs.csv", "summary.json", "fig7.png", "targets.png",
                           "hand_error.png", "stereo.mp4"}) {
    EXPECT_TRUE(fs::exists(dir.path() / "a" / file)) << file << " is missing";
  }
  EXPECT_EQ(summary["ticks"], 300);
  EXPECT_EQ(summary["frames"], 15);
  EXPECT_EQ(summary["penetrations"], 0);
  for (const char* key : {"detection_rate", "tracking_rmse_m", "min_distance_m", "step_time_us", "deadline_misses",
                          "occlusion_state_changes", "target_visible_fraction"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  const LogTable log = ReadCsvLog(dir.File("a/log.csv"));
  EXPECT_EQ(log.rows(), 300u);
  for (const char* column : {"t_ns", "tick", "d_m", "force_mps", "f_d", "zone", "closest_a", "closest_b", "err_right_m",
                             "err_left_m", "true_right_x", "target_left_z"}) {
    EXPECT_TRUE(log.HasColumn(column)) << column;
  }
  cv::VideoCapture video(dir.File("a/stereo.mp4"));
  ASSERT_TRUE(video.isOpened()) << "stereo.mp4 must be a finalised, playable file";
  cv::Mat image;
  EXPECT_TRUE(video.read(image));
  EXPECT_EQ(image.cols, 1280);
}

TEST(PipelineRun, SimTracksTheTargetsAndTheHeadFollowsThem) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream console;
  const nlohmann::json s = RunPipeline(SimRun(dir.File("run"), 3.0), console);
  // Perception issue's bounds: the 10 Hz tracker within a few centimetres of the truth.
  for (const char* hand : {"right", "left"}) {
    ASSERT_TRUE(s["tracking_rmse_m"][hand].is_number()) << hand << " never tracked";
    EXPECT_LT(s["tracking_rmse_m"][hand].get<double>(), 0.03) << hand;
    EXPECT_GT(s["detection_rate"][hand].get<double>(), 0.8) << hand;
  }
  const LogTable log = ReadCsvLog(dir.File("run/log.csv"));
  const std::vector<double> gaze = log.Doubles("gaze_error_rad");
  EXPECT_LT(gaze.back(), 0.15) << "the gaze task aims the head at the targets' midpoint";
}

TEST(PipelineRun, DatasetRunIsDeterministicAndMatchesTheGroundTruth) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream console;
  RunOptions o = DatasetRun(SmallDataset().string(), dir.File("a"));
  const nlohmann::json s = RunPipeline(o, console);
  o.out = dir.File("b");
  RunPipeline(o, console);
  EXPECT_EQ(ReadFile(dir.File("a/log.csv")), ReadFile(dir.File("b/log.csv")));
  EXPECT_EQ(s["frames"], 30);
  EXPECT_EQ(s["penetrations"], 0);
  for (const char* hand : {"right", "left"}) EXPECT_LT(s["tracking_rmse_m"][hand].get<double>(), 0.02) << hand;
}

// A dataset's cameras are fixed in B (T_BS): occlusion avoidance protects their lines of
// sight, so the gaze capsules start at the rig's midpoint, not at the head; replay reads it
// from the run block.
TEST(PipelineRun, DatasetGazeCapsulesStartAtTheDatasetsCameras) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream console;
  RunOptions o = DatasetRun(SmallDataset().string(), dir.File("ds"));
  o.duration_s = 0.5;
  const nlohmann::json s = RunPipeline(o, console);
  const calibration::StereoRig rig = calibration::ReadStereoRig(SmallDataset() / "mav0" / "cam0" / "sensor.yaml",
                                                                SmallDataset() / "mav0" / "cam1" / "sensor.yaml");
  const Eigen::Vector3d expected = 0.5 * (rig.X_BC0.translation() + rig.X_BC1.translation());
  ASSERT_TRUE(s["run"].contains("gaze_origin_B")) << s["run"].dump();
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(s["run"]["gaze_origin_B"][k].get<double>(), expected[k]);
  EXPECT_TRUE(s["occlusion_avoidance"].get<bool>());

  EXPECT_FALSE(RunPipeline(SimRun(dir.File("sim"), 0.2), console)["run"].contains("gaze_origin_B"))
      << "the sim's cameras are in the head";
}

TEST(PipelineRun, CameraReadsAnImageSequenceAndAVideoFile) {
  pointguard::testing::ScratchDir dir;
  const fs::path mav0 = SmallDataset() / "mav0";
  const LogTable index = ReadCsvLog((mav0 / "cam0" / "data.csv").string());
  cv::VideoWriter left_video(dir.File("left.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(640, 480), false);
  cv::VideoWriter right_video(dir.File("right.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(640, 480), false);
  ASSERT_TRUE(left_video.isOpened() && right_video.isOpened());
  for (std::size_t i = 0; i < index.rows(); ++i) {
    const std::string name(index.Cell(i, 1));
    const cv::Mat left = cv::imread((mav0 / "cam0" / "data" / name).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat right = cv::imread((mav0 / "cam1" / "data" / name).string(), cv::IMREAD_GRAYSCALE);
    char file[64];
    std::snprintf(file, sizeof file, "left_%04zu.png", i);
    cv::imwrite(dir.File(file), left);
    std::snprintf(file, sizeof file, "right_%04zu.png", i);
    cv::imwrite(dir.File(file), right);
    left_video.write(left);
    right_video.write(right);
  }
  left_video.release();
  right_video.release();
  for (const std::string& spec : {dir.File("left_%04d.png") + "," + dir.File("right_%04d.png"),
                                  dir.File("left.avi") + "," + dir.File("right.avi")}) {
    RunOptions o;
    o.source = SourceKind::kCamera;
    o.input = spec;
    o.calibration = mav0.string();
    o.no_dds = true;
    o.video = false;
    o.plots = false;
    o.out = dir.File("camera");
    std::ostringstream console;
    const nlohmann::json s = RunPipeline(o, console);
    EXPECT_TRUE(s["run"]["realtime"].get<bool>()) << "cameras always run in real time";
    EXPECT_GE(s["frames"].get<int>(), 25) << spec;
    EXPECT_GT(s["detection_rate"]["right"].get<double>(), 0.8) << spec;
    EXPECT_EQ(s["penetrations"], 0);
  }
}

TEST(PipelineRun, MissingDatasetIsNamed) {
  pointguard::testing::ScratchDir dir;
  RunOptions o;
  o.source = SourceKind::kDataset;
  o.input = dir.File("no-such-dataset");
  o.out = dir.File("out");
  std::ostringstream console;
  try {
    RunPipeline(o, console);
    FAIL() << "expected an error for a missing dataset";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "--dataset: '" + o.input + "' is not a directory");
  }
}

TEST(PipelineRun, CameraThatCannotOpenIsNamed) {
  pointguard::testing::ScratchDir dir;
  RunOptions o;
  o.source = SourceKind::kCamera;
  o.input = dir.File("absent_left.avi") + "," + dir.File("absent_right.avi");
  o.calibration = (SmallDataset() / "mav0").string();
  o.out = dir.File("out");
  o.no_dds = true;
  std::ostringstream console;
  try {
    RunPipeline(o, console);
    FAIL() << "expected an error for a camera that cannot open";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("absent_left.avi"), std::string::npos) << e.what();
  }
}

TEST(PipelineRun, BadConfigFieldStopsTheRunBeforeItStarts) {
  pointguard::testing::ScratchDir dir;
  std::ofstream(dir.File("bad.yaml")) << "controller:\n  task_gain: fast\n";
  RunOptions o = SimRun(dir.File("out"), 1.0);
  o.config_file = dir.File("bad.yaml");
  std::ostringstream console;
  try {
    RunPipeline(o, console);
    FAIL() << "expected a config error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), dir.File("bad.yaml") + ": controller.task_gain: 'fast' is not a number");
  }
  EXPECT_FALSE(fs::exists(dir.File("out/log.csv"))) << "nothing runs on a bad config";
}

// Perception stalls for 1.5 s mid-run (the dataset has no frames then): the controller keeps
// its 5 ms ticks, the targets go lost after lost_after_s and the hands hold their last goals.
TEST(PipelineRun, PerceptionStallKeepsTheControlRateAndHoldsTheLostTargets) {
  pointguard::testing::ScratchDir dir;
  const fs::path copy = dir.path() / "gap";
  fs::copy(SmallDataset(), copy, fs::copy_options::recursive);
  const std::int64_t t0 = ReadCsvLog((copy / "mav0/cam0/data.csv").string()).Int64s("#timestamp [ns]").front();
  for (const char* cam : {"cam0", "cam1"}) {
    const fs::path csv = copy / "mav0" / cam / "data.csv";
    std::istringstream in(ReadFile(csv));
    std::ofstream out(csv);
    for (std::string line; std::getline(in, line);) {
      if (line[0] != '#') {
        const std::int64_t t = std::stoll(line.substr(0, line.find(',')));
        if (t - t0 >= 1'000'000'000 && t - t0 < 2'500'000'000) continue;  // the stall
      }
      out << line << '\n';
    }
  }
  const RunOptions o = DatasetRun(copy.string(), dir.File("out"));
  std::ostringstream console;
  const nlohmann::json s = RunPipeline(o, console);
  EXPECT_EQ(s["frames"], 15);
  const LogTable log = ReadCsvLog(dir.File("out/log.csv"));
  const std::vector<std::int64_t> t = log.Int64s("t_ns");
  ASSERT_EQ(t.size(), 600u) << "one row per 5 ms tick through the stall";
  for (std::size_t i = 1; i < t.size(); ++i) ASSERT_EQ(t[i] - t[i - 1], 5'000'000) << "tick " << i;
  const std::vector<std::string> state = log.Texts("track_right");
  const std::vector<double> goal = log.Doubles("target_right_x");
  std::size_t lost = 0;
  bool seen = false;  // before the first frame the target is lost too (never seen)
  for (std::size_t i = 0; i < t.size(); ++i) {
    seen = seen || state[i] == "tracking";
    if (!seen || state[i] != "lost") continue;
    ++lost;
    EXPECT_EQ(goal[i], goal[i - 1]) << "a lost target holds its last goal (tick " << i << ")";
  }
  EXPECT_GT(lost, 100u) << "1.5 s without frames must lose the target";
  EXPECT_EQ(state.back(), "tracking") << "the target is found again after the stall";
  EXPECT_EQ(s["penetrations"], 0);
  EXPECT_EQ(s["invalid_steps"], 0);
}

}  // namespace
}  // namespace pointguard::app
