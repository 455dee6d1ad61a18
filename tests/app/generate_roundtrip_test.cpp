// `pointguard generate` end to end (issue acceptance): a generated dataset reads back through
// EurocReader with the very images, timestamps and ground truth that were rendered, and the
// same options give the same bytes.
#include <gtest/gtest.h>

#include <chrono>

#include <filesystem>
#include <fstream>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "support/child_process.h"
#include "support/scratch_dir.h"

namespace pointguard::datasets {
namespace {

namespace fs = std::filesystem;

using pointguard::testing::ScratchDir;

app::GenerateOptions SmallRun(const std::string& scenario, const fs::path& out) {
  app::GenerateOptions options;
  options.scenario = scenario;
  options.out = out;
  options.width_px = 320;
  options.height_px = 240;
  options.duration_s = 0.5;
  options.rate_hz = 10;
  options.noise_sigma = 2.0;  // noise exercises the per-frame seeds too
  options.seed = 5;
  options.robot_model = fs::path(POINTGUARD_SOURCE_DIR) / "robot_sim" / "models" / "humanoid.yaml";
  return options;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Generate, DatasetReadsBackAsRendered) {
  const ScratchDir scratch;
  const fs::path dir = scratch / "roundtrip";
  const app::GenerateOptions options = SmallRun("random_walk", dir);
  const app::GenerateReport report = app::GenerateDataset(options);
  ASSERT_EQ(report.frames, 5u);

  app::SyntheticSequence sequence(options);
  EurocReader reader(dir);
  ASSERT_EQ(reader.size(), sequence.size());
  ASSERT_TRUE(reader.targets().has_value());
  EXPECT_EQ(reader.targets()->tag_size_m, 0.08);
  ASSERT_EQ(reader.targets()->targets.size(), 2u);
  EXPECT_EQ(reader.targets()->Find(0)->hand, Hand::kRight);
  EXPECT_EQ(reader.targets()->Find(1)->hand, Hand::kLeft);
  EXPECT_TRUE(reader.rig().X_BC0.isApprox(sequence.rig().X_BC0, 1e-12));
  EXPECT_EQ(reader.rig().cam1.fu, sequence.rig().cam1.fu);
  EXPECT_EQ(reader.rig().rate_hz, 10);

  StereoFrame frame;
  for (std::size_t k = 0; reader.Next(frame); ++k) {
    const app::SyntheticSequence::Frame expected = sequence.Render(k);
    EXPECT_EQ(frame.t_ns, expected.t_ns);
    EXPECT_EQ(frame.t_ns - reader.timestamps_ns()[0], static_cast<std::int64_t>(k) * 100'000'000);
    EXPECT_EQ(cv::norm(frame.left, expected.view.left.image, cv::NORM_INF), 0) << "left " << k;
    EXPECT_EQ(cv::norm(frame.right, expected.view.right.image, cv::NORM_INF), 0) << "right " << k;
    const auto truth = reader.TruthAt(frame.t_ns);
    ASSERT_EQ(truth.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(truth[i].id, static_cast<int>(i));
      EXPECT_EQ(truth[i].p_BT, expected.X_BT[i].translation()) << "bit-exact ground truth";
    }
    const auto corners = reader.CornersAt(frame.t_ns);
    ASSERT_EQ(corners.size(), 4u);
    for (const CornerTruth& row : corners) {
      const robot_sim::TargetView& seen =
          (row.camera == 0 ? expected.view.left : expected.view.right).targets[static_cast<std::size_t>(row.id)];
      EXPECT_EQ(row.visible_fraction, seen.visible_fraction);
      for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(row.corners_px[c], seen.corners_px[c]);
    }
  }
}

TEST(Generate, SameOptionsGiveTheSameBytes) {
  const ScratchDir scratch;
  const fs::path a = scratch / "bytes_a", b = scratch / "bytes_b";
  app::GenerateDataset(SmallRun("arc", a));
  app::GenerateDataset(SmallRun("arc", b));
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), a);
    EXPECT_EQ(ReadBytes(entry.path()), ReadBytes(b / relative)) << relative;
    ++files;
  }
  EXPECT_EQ(files, 2u * (5 + 2) + 3u) << "5 PNGs, data.csv and sensor.yaml per camera; targets0's 3 files";
}

TEST(Generate, OccludedScenarioRecordsTheOcclusion) {
  const ScratchDir scratch;
  const fs::path dir = scratch / "occluded";
  app::GenerateOptions options = SmallRun("occluded", dir);
  options.duration_s = 2.0;
  options.noise_sigma = 0;
  app::GenerateDataset(options);
  EurocReader reader(dir);
  int occluded = 0, visible = 0;
  for (const CornerTruth& row : reader.corner_truth()) {
    if (row.id != 0 || row.camera != 0) continue;
    occluded += row.visibility == Visibility::kOccluded;
    visible += row.visibility == Visibility::kVisible;
  }
  EXPECT_GT(occluded, 0) << "the right target passes behind the hand";
  EXPECT_GT(visible, 0) << "and is clear of it before and after";
}

TEST(Generate, MotionBlurKeepsTheFrameTimeTruth) {
  const ScratchDir scratch;
  app::GenerateOptions options = SmallRun("fast", scratch / "blur");
  options.noise_sigma = 0;
  app::SyntheticSequence sharp(options);
  options.exposure_s = 0.02;
  app::SyntheticSequence blurred(options);
  const app::SyntheticSequence::Frame a = sharp.Render(3), b = blurred.Render(3);
  EXPECT_TRUE(a.X_BT[0].isApprox(b.X_BT[0], 0));
  EXPECT_EQ(a.view.left.targets[0].corners_px[0], b.view.left.targets[0].corners_px[0]);
  EXPECT_GT(cv::norm(a.view.left.image, b.view.left.image, cv::NORM_INF), 30)
      << "a target moving ~1 m/s smears over 20 ms";
  options.exposure_s = 0.2;  // longer than the 0.1 s frame period
  EXPECT_THROW(app::SyntheticSequence{options}, std::invalid_argument);
}

TEST(Generate, BadOptionsNameTheOption) {
  const ScratchDir scratch;
  app::GenerateOptions options = SmallRun("arc", scratch / "bad");
  options.rate_hz = -1;
  try {
    app::GenerateDataset(options);
    ADD_FAILURE() << "expected an error for --rate -1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--rate"), std::string::npos) << e.what();
  }
  options = SmallRun("spiral", scratch / "bad2");
  EXPECT_THROW(app::GenerateDataset(options), std::invalid_argument);
}

// SIGINT during `generate` left empty data.csv files beside the images and half a line in
// corners.csv: now it ends after a whole frame, and the dataset reads back.
TEST(GenerateRoundTrip, SigintLeavesWholeFramesThatReadBack) {
  const ScratchDir scratch;
  const fs::path out = scratch / "sigint";
  ASSERT_TRUE(fs::exists(pointguard::testing::PointguardBinary())) << pointguard::testing::PointguardBinary();
  const pid_t child = pointguard::testing::SpawnPointguard(
      {"generate", "static", "--duration", "600", "--width", "160", "--height", "120", "--out", out.string()}, true);
  ASSERT_GE(child, 0);
  pointguard::testing::WaitForFileLargerThan(out / "mav0" / "cam0" / "data.csv", 200, std::chrono::seconds(60),
                                             std::chrono::milliseconds(20));
  int status = 0;
  ASSERT_TRUE(pointguard::testing::InterruptAndWait(child, status));
  ASSERT_TRUE(WIFEXITED(status)) << "generate must stop cleanly, not die of the signal";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EurocReader reader(out);
  EXPECT_GT(reader.size(), 0u);
  EXPECT_LT(reader.size(), 6000u) << "stopped before its 600 s";
  EXPECT_EQ(reader.ground_truth().size(), 2 * reader.size()) << "every frame's truth rows";
  EXPECT_EQ(reader.corner_truth().size(), 4 * reader.size());
  for (const char* file : {"cam0/data.csv", "cam1/data.csv", "targets0/data.csv", "targets0/corners.csv"}) {
    const std::string text = ReadBytes(out / "mav0" / file);
    ASSERT_FALSE(text.empty()) << file;
    EXPECT_EQ(text.back(), '\n') << file << " ends in a whole line";
  }
}

}  // namespace
}  // namespace pointguard::datasets
