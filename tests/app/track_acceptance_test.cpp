// Acceptance of `track` on datasets written by `pointguard generate` (its library,
// app::GenerateDataset): accuracy, detection rate, occlusion, and bad input.
#include "pointguard/perception/track_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/perception/frame_source.h"
#include "pointguard/robot_sim/stereo_renderer.h"
#include "support/scratch_dir.h"

namespace pointguard::perception {
namespace {

using pointguard::testing::ScratchDir;

std::filesystem::path Generate(const std::filesystem::path& dir, const std::string& scenario,
                               double duration_s, double noise = 0, double blur = 0,
                               std::uint64_t seed = 1) {
  app::GenerateOptions options;
  options.scenario = scenario;
  options.duration_s = duration_s;
  options.noise_sigma = noise;
  options.blur_sigma_px = blur;
  options.seed = seed;
  options.out = dir;
  app::GenerateDataset(options);
  return dir;
}

TrackSummary Track(const std::filesystem::path& dataset, const std::filesystem::path& out,
                   std::string* log_text = nullptr) {
  TrackOptions options;
  options.dataset = dataset;
  options.out = out;
  std::ostringstream log;
  TrackSummary summary = RunTrack(options, log);
  if (log_text != nullptr) *log_text = log.str();
  return summary;
}

void ExpectAccurate(const TrackSummary& summary, double max_depth_ratio) {
  ASSERT_EQ(summary.targets.size(), 2u);
  for (const TargetTrackSummary& t : summary.targets) {
    ASSERT_GT(t.fully_visible, 0u) << "target " << t.id << " must be in view";
    EXPECT_GE(t.detection_rate, 0.99) << "target " << t.id;
    ASSERT_TRUE(t.rmse_depth_ratio.has_value()) << "the generated dataset has ground truth";
    EXPECT_LE(*t.rmse_depth_ratio, max_depth_ratio) << "target " << t.id << " RMSE " << *t.rmse_m;
    EXPECT_EQ(t.outliers, 0u) << "target " << t.id;
  }
}

TEST(TrackAcceptance, CleanImagesWithinTwoPermilleOfDepthAndEveryVisibleFrameDetected) {
  ScratchDir dir;
  const auto dataset = Generate(dir / "arc", "arc", 2.0);
  const TrackSummary summary = Track(dataset, dir / "out");
  EXPECT_EQ(summary.frames, 20u);
  EXPECT_EQ(summary.dropped, 0u);
  ExpectAccurate(summary, 0.002);
  // The files of the contract.
  std::ifstream csv(dir / "out" / "targets.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, summary.targets[0].rows + summary.targets[1].rows);
  std::ifstream json_file(dir / "out" / "summary.json");
  const nlohmann::json json = nlohmann::json::parse(json_file);
  EXPECT_EQ(json.at("frames"), 20);
  for (const char* key : {"detection_rate", "rmse_m", "p95_m"}) {
    EXPECT_TRUE(json.at("targets")[0].contains(key)) << key;
  }
  EXPECT_TRUE(json.at("processing_ms").contains("median"));
  EXPECT_TRUE(json.at("processing_ms").contains("p99"));
}

// On `random_walk` target 0 passes behind the robot's hand for half a second: in the frames in
// which it is unseen it is a prediction, lost (and not written) once the prediction's sigma
// exceeds the tracker's bound, never a sighted row.
TEST(TrackAcceptance, MildNoiseAndBlurWithinTwoPermilleOfDepth) {
  ScratchDir dir;
  const auto dataset = Generate(dir / "walk", "random_walk", 2.0, 2.0, 0.5, 3);
  const TrackSummary summary = Track(dataset, dir / "out");
  ExpectAccurate(summary, 0.002);
  const TargetTrackSummary& hidden = summary.targets[0];
  EXPECT_GT(hidden.lost_frames, 0u) << "target 0 is hidden behind the hand for a while";
  EXPECT_EQ(hidden.unflagged_far_rows, 0u);
  EXPECT_LE(hidden.rows - hidden.coasting_rows, hidden.triangulated)
      << "a sighted row has a triangulated sighting";
}

TEST(TrackAcceptance, HeavyNoiseAndBlurWithinFivePermilleOfDepth) {
  ScratchDir dir;
  const auto dataset = Generate(dir / "arc", "arc", 2.0, 8.0, 1.2, 4);
  ExpectAccurate(Track(dataset, dir / "out"), 0.005);
}

TEST(TrackAcceptance, OccludedTargetIsLostWithinItsStalenessTimeAndNeverHallucinated) {
  ScratchDir dir;
  const auto dataset = Generate(dir / "occluded", "occluded", 4.0);
  DatasetFrameSource source(dataset);
  const datasets::EurocReader& reader = source.reader();
  TargetPerceptionSettings settings;
  TargetPerception perception(reader.rig(), *reader.targets(), settings);
  const double lost_after_s = settings.tracking.lost_after_s;
  datasets::StereoFrame frame;
  std::int64_t hidden_since_ns = -1;
  double longest_hidden_s = 0;
  int lost_checks = 0;
  while (source.Next(frame) == FrameStatus::kFrame) {
    const PerceptionFrame& result = perception.Process(frame);
    // Target 0 (the right hand's) passes behind the robot's hand.
    bool hidden_in_an_eye = false, visible_in_both = true;
    for (const datasets::CornerTruth& c : reader.CornersAt(frame.t_ns)) {
      if (c.id != 0) continue;
      if (c.visibility == datasets::Visibility::kOutOfView || c.visible_fraction < 0.5) {
        hidden_in_an_eye = true;
      }
      if (c.visibility != datasets::Visibility::kVisible) visible_in_both = false;
    }
    const TagSighting* s = result.detection.Find(0);
    const bool triangulated = s != nullptr && s->status == SightingStatus::kTriangulated;
    if (hidden_in_an_eye) {
      EXPECT_FALSE(triangulated) << "hallucinated target 0 at " << frame.t_ns << " ns";
    }
    if (triangulated) {
      for (const datasets::TargetPoint& p : reader.TruthAt(frame.t_ns)) {
        if (p.id == 0) {
          EXPECT_LT((s->p_BT - p.p_BT).norm(), 0.01) << "at " << frame.t_ns << " ns";
        }
      }
    }
    if (visible_in_both) {
      hidden_since_ns = -1;
    } else if (hidden_in_an_eye) {
      if (hidden_since_ns < 0) hidden_since_ns = frame.t_ns;
      const double hidden_s = (frame.t_ns - hidden_since_ns) * 1e-9;
      longest_hidden_s = std::max(longest_hidden_s, hidden_s);
      // Hidden for longer than the staleness time (plus the frame before it was hidden):
      if (hidden_s > lost_after_s) {
        EXPECT_EQ(result.targets[0].state, TrackState::kLost) << "at " << frame.t_ns << " ns";
        ++lost_checks;
      }
    }
    EXPECT_NE(result.targets[1].state, TrackState::kLost) << "target 1 stays in view";
  }
  EXPECT_GT(longest_hidden_s, lost_after_s) << "the scenario must hide target 0 long enough";
  EXPECT_GT(lost_checks, 0);
}

// A dataset of a rig unlike the generator's, written with the dataset writer: EuRoC's cam0/cam1
// intrinsics and strong barrel distortion (k1 = -0.28) at 752x480, the right camera rotated by
// 2 degrees, a 0.11 m baseline, 15 Hz, tag ids 42 and 317 of 0.12 m. `track` gets all of it
// from the files only.
std::filesystem::path WriteOtherRigDataset(const std::filesystem::path& dir) {
  auto camera = [](double f, std::array<double, 4> d) {
    calibration::CameraModel c;
    c.width_px = 752;
    c.height_px = 480;
    c.fu = f;
    c.fv = f * 1.002;
    c.cu = 367.2;
    c.cv = 248.4;
    c.distortion = d;
    return c;
  };
  calibration::StereoRig rig;
  rig.cam0 = camera(458.654, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  rig.cam1 = camera(457.587, {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05});
  Eigen::Matrix3d R_BC;  // optical -> base (x forward, y left, z up)
  R_BC << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  rig.X_BC0.linear() = R_BC;
  rig.X_BC0.translation() = Eigen::Vector3d(0.04, 0.055, 1.1);
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = (Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(-0.015, Eigen::Vector3d::UnitX()))
                        .matrix();
  X_C0C1.translation() = Eigen::Vector3d(0.11, 0.001, -0.0007);
  rig.X_BC1 = rig.X_BC0 * X_C0C1;
  rig.rate_hz = 15;
  datasets::TargetsDescription targets;
  targets.tag_size_m = 0.12;
  targets.targets = {{42, datasets::Hand::kRight}, {317, datasets::Hand::kLeft}};

  robot_sim::RenderSettings look;
  look.tag_size_m = targets.tag_size_m;
  look.noise_sigma = 2;
  look.blur_sigma_px = 0.5;
  robot_sim::StereoRenderer renderer(
      rig, look, robot_sim::MakeBackground(robot_sim::DefaultBackgroundPhoto(), 7));
  datasets::EurocWriter writer(dir, rig, targets);
  constexpr int kFrames = 24;
  for (int k = 0; k < kFrames; ++k) {
    const std::int64_t t_ns = 1'000'000'000 + k * 1'000'000'000LL / 15;
    // Both tags recede from 0.45 m to 1.35 m in C0, one left and one right of the axis.
    const double depth = 0.45 + 0.9 * k / (kFrames - 1);
    robot_sim::Scene scene;
    for (int t = 0; t < 2; ++t) {
      const double side = t == 0 ? -1 : 1;
      Eigen::Isometry3d X_C0T = Eigen::Isometry3d::Identity();
      X_C0T.translation() = Eigen::Vector3d(side * (0.09 + 0.13 * depth), 0.03 * depth, depth);
      X_C0T.linear() = Eigen::AngleAxisd(0.35, Eigen::Vector3d(0.3, side, 0.2).normalized()).matrix();
      scene.targets.push_back({targets.targets[t].id, rig.X_BC0 * X_C0T});
    }
    const robot_sim::StereoView view = renderer.Render(scene, static_cast<std::uint64_t>(k + 1));
    writer.Write(t_ns, view.left.image, view.right.image);
    for (int t = 0; t < 2; ++t) {
      writer.WriteTruth({t_ns, scene.targets[t].id, scene.targets[t].X_BT.translation()});
      for (int cam = 0; cam < 2; ++cam) {
        const robot_sim::TargetView& seen = (cam == 0 ? view.left : view.right).targets[t];
        datasets::CornerTruth corners;
        corners.t_ns = t_ns;
        corners.id = seen.id;
        corners.camera = cam;
        corners.visibility = seen.visibility == datasets::Visibility::kVisible
                                 ? datasets::Visibility::kVisible
                                 : (seen.visibility == datasets::Visibility::kOccluded
                                        ? datasets::Visibility::kOccluded
                                        : datasets::Visibility::kOutOfView);
        corners.visible_fraction = seen.visible_fraction;
        corners.corners_px = seen.corners_px;
        writer.WriteCorners(corners);
      }
    }
  }
  writer.Close();
  return dir;
}

TEST(TrackAcceptance, AnotherRigTagIdsAndSizeComeFromTheDatasetFiles) {
  ScratchDir dir;
  const auto dataset = WriteOtherRigDataset(dir / "euroc_rig");
  const TrackSummary summary = Track(dataset, dir / "out");
  EXPECT_EQ(summary.frames, 24u);
  ExpectAccurate(summary, 0.002);
  EXPECT_EQ(summary.targets[0].id, 42);
  EXPECT_EQ(summary.targets[1].id, 317);
  EXPECT_GE(summary.targets[0].fully_visible + summary.targets[1].fully_visible, 44u)
      << "the poses must keep both tags in view of both cameras";
  // 24 frames at 15 Hz span 1.6 s.
  EXPECT_NEAR(summary.dataset_s, 1.6, 1e-6);
}

// A short clean dataset for the bad-input cases.
class TrackBadInput : public ::testing::Test {
 protected:
  void SetUp() override { dataset_ = Generate(dir_ / "static", "static", 0.4); }
  std::filesystem::path Image(int camera, std::size_t index) const {
    datasets::EurocReader reader(dataset_);
    return reader.root() / ("cam" + std::to_string(camera)) / "data" /
           (std::to_string(reader.timestamps_ns()[index]) + ".png");
  }
  ScratchDir dir_;
  std::filesystem::path dataset_;
};

TEST_F(TrackBadInput, CorruptPngIsDroppedNamedAndTheRunContinues) {
  const auto bad = Image(0, 1);
  { std::ofstream(bad, std::ios::binary | std::ios::trunc) << "\x89PNG\r\n\x1a\n garbage"; }
  std::string log;
  const TrackSummary summary = Track(dataset_, dir_ / "out", &log);
  EXPECT_EQ(summary.dropped, 1u);
  EXPECT_EQ(summary.frames, 3u) << "the other frames are processed";
  EXPECT_NE(log.find(bad.filename().string()), std::string::npos) << log;
  ASSERT_EQ(summary.drop_messages.size(), 1u);
  EXPECT_NE(summary.drop_messages[0].find("cannot read"), std::string::npos) << summary.drop_messages[0];
}

TEST_F(TrackBadInput, ImageOfTheWrongSizeIsDroppedWithBothSizes) {
  cv::imwrite(Image(1, 2).string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(100)));
  const TrackSummary summary = Track(dataset_, dir_ / "out");
  EXPECT_EQ(summary.dropped, 1u);
  EXPECT_EQ(summary.frames, 3u);
  ASSERT_EQ(summary.drop_messages.size(), 1u);
  EXPECT_NE(summary.drop_messages[0].find("320x240"), std::string::npos) << summary.drop_messages[0];
  EXPECT_NE(summary.drop_messages[0].find("640x480"), std::string::npos) << summary.drop_messages[0];
}

TEST_F(TrackBadInput, MissingRightImageIsNamed) {
  const auto missing = Image(1, 3);
  std::filesystem::remove(missing);
  try {
    Track(dataset_, dir_ / "out");
    FAIL() << "expected the missing image to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.filename().string()), std::string::npos) << e.what();
  }
}

TEST_F(TrackBadInput, FramesOutOfOrderAreNamedWithTheirLine) {
  for (const char* cam : {"cam0", "cam1"}) {
    const auto csv = dataset_ / "mav0" / cam / "data.csv";
    std::ifstream in(csv);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    in.close();
    ASSERT_GE(lines.size(), 4u);
    std::swap(lines[2], lines[3]);
    std::ofstream out(csv, std::ios::trunc);
    for (const auto& line : lines) out << line << '\n';
  }
  try {
    Track(dataset_, dir_ / "out");
    FAIL() << "expected the non-monotonic timestamps to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("data.csv"), std::string::npos) << e.what();
  }
}

TEST_F(TrackBadInput, OlderFrameIsIgnoredByThePipeline) {
  datasets::EurocReader reader(dataset_);
  TargetPerception perception(reader.rig(), *reader.targets());
  const datasets::StereoFrame second = reader.Read(1), first = reader.Read(0);
  EXPECT_EQ(perception.Process(second).update, UpdateStatus::kOk);
  EXPECT_EQ(perception.Process(first).update, UpdateStatus::kOutOfOrder);
  EXPECT_EQ(perception.tracker().last_update_ns(), second.t_ns);
}

TEST_F(TrackBadInput, DatasetWithoutTargetsIsRefusedByName) {
  std::filesystem::remove_all(dataset_ / "mav0" / "targets0");
  try {
    Track(dataset_, dir_ / "out");
    FAIL() << "expected the missing targets0 to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("targets0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pointguard::perception
