// Stereo tag measurement on rendered rigs (robot_sim's renderer): accuracy across rigs and
// the checks that reject what the geometry cannot explain.
#include "pointguard/perception/stereo_tag_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "pointguard/perception/target_perception.h"
#include "pointguard/robot_sim/stereo_renderer.h"

namespace pointguard::perception {
namespace {

struct RigCase {
  const char* name;
  calibration::StereoRig rig;
  int ids[2];
  double tag_size_m;
};

calibration::CameraModel Camera(int w, int h, double f, std::array<double, 4> d) {
  calibration::CameraModel c;
  c.width_px = w;
  c.height_px = h;
  c.fu = f;
  c.fv = f * 0.998;
  c.cu = w / 2.0 - 3.2;
  c.cv = h / 2.0 + 1.7;
  c.distortion = d;
  return c;
}

// B = a robot-like base frame: x forward, z up; the rig looks along +x.
calibration::StereoRig MakeRig(const calibration::CameraModel& c0, const calibration::CameraModel& c1,
                               double baseline_m, const Eigen::Matrix3d& R_C0C1) {
  calibration::StereoRig rig;
  rig.cam0 = c0;
  rig.cam1 = c1;
  Eigen::Matrix3d R_BC;  // optical (x right, y down, z forward) -> base (x forward, y left, z up)
  R_BC << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  rig.X_BC0.linear() = R_BC;
  rig.X_BC0.translation() = Eigen::Vector3d(0.05, 0.0325, 1.2);
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = R_C0C1;
  X_C0C1.translation() = Eigen::Vector3d(baseline_m, 0.0008, -0.0005);
  rig.X_BC1 = rig.X_BC0 * X_C0C1;
  rig.rate_hz = 10;
  return rig;
}

std::vector<RigCase> RigCases() {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d rotated = (Eigen::AngleAxisd(0.035, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(-0.012, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()))
                                      .matrix();
  // EuRoC MAV cam0's intrinsics and distortion (k1 = -0.28).
  const calibration::CameraModel euroc0 =
      Camera(752, 480, 458.654, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  const calibration::CameraModel euroc1 =
      Camera(752, 480, 457.587, {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05});
  return {
      {"default_640x480", MakeRig(Camera(640, 480, 460, {-0.06, 0.011, -2e-4, 5e-4}),
                                  Camera(640, 480, 461, {-0.058, 0.011, -2e-4, 5e-4}), 0.065, I),
       {0, 1}, 0.08},
      {"wide_1024x768", MakeRig(Camera(1024, 768, 620, {0.02, -0.01, 0, 0}),
                                Camera(1024, 768, 622, {0.02, -0.01, 0, 0}), 0.12, I),
       {3, 4}, 0.08},
      {"euroc_distortion", MakeRig(euroc0, euroc1, 0.11, I), {0, 1}, 0.08},
      {"rotated_cameras", MakeRig(Camera(640, 480, 460, {-0.05, 0.01, 0, 0}),
                                  Camera(640, 480, 458, {-0.05, 0.01, 0, 0}), 0.07, rotated),
       {0, 1}, 0.08},
      {"other_ids_and_size", MakeRig(Camera(640, 480, 460, {-0.06, 0.011, 0, 0}),
                                     Camera(640, 480, 461, {-0.06, 0.011, 0, 0}), 0.065, I),
       {42, 317}, 0.12},
  };
}

datasets::TargetsDescription Targets(const RigCase& c) {
  datasets::TargetsDescription targets;
  targets.tag_size_m = c.tag_size_m;
  targets.targets = {{c.ids[0], datasets::Hand::kRight}, {c.ids[1], datasets::Hand::kLeft}};
  return targets;
}

// A tag at depth `depth_m` in front of cam0, `lateral_m` to its right, facing it with a tilt.
Eigen::Isometry3d TagInFront(const calibration::StereoRig& rig, double depth_m, double lateral_m,
                             double vertical_m, const Eigen::Vector3d& tilt) {
  Eigen::Isometry3d X_C0T = Eigen::Isometry3d::Identity();
  X_C0T.translation() = Eigen::Vector3d(lateral_m, vertical_m, depth_m);
  X_C0T.linear() = Eigen::AngleAxisd(tilt.norm(), tilt.normalized()).matrix();
  return rig.X_BC0 * X_C0T;
}

struct Accuracy {
  double rms_depth_ratio = 0;
  int sightings = 0, expected = 0;
};

// Both targets over depths 0.4-1.4 m; the RMS of |p_BT error| / depth over all sightings.
Accuracy Measure(const RigCase& c, double noise, double blur, int frames) {
  robot_sim::RenderSettings look;
  look.tag_size_m = c.tag_size_m;
  look.noise_sigma = noise;
  look.blur_sigma_px = blur;
  robot_sim::StereoRenderer renderer(c.rig, look,
                                     robot_sim::MakeBackground(robot_sim::DefaultBackgroundPhoto(), 5));
  StereoTagDetector detector(c.rig, Targets(c));
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  double sum_sq = 0;
  Accuracy a;
  for (int k = 0; k < frames; ++k) {
    const double depth = 0.4 + 1.0 * k / std::max(1, frames - 1);
    robot_sim::Scene scene;
    for (int t = 0; t < 2; ++t) {
      const double side = t == 0 ? -1 : 1;
      const double lateral = side * (0.08 + 0.12 * depth) + 0.03 * u(rng);
      scene.targets.push_back({c.ids[t], TagInFront(c.rig, depth + 0.05 * u(rng), lateral,
                                                    0.1 * depth * u(rng),
                                                    Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.4 * u(rng)))});
    }
    const robot_sim::StereoView view = renderer.Render(scene, static_cast<std::uint64_t>(k + 1));
    datasets::StereoFrame frame;
    frame.t_ns = k * 100'000'000LL;
    frame.left = view.left.image;
    frame.right = view.right.image;
    const StereoDetection detection = detector.Detect(frame);
    for (int t = 0; t < 2; ++t) {
      if (view.left.targets[t].visibility != datasets::Visibility::kVisible ||
          view.right.targets[t].visibility != datasets::Visibility::kVisible) {
        continue;
      }
      ++a.expected;
      const TagSighting* s = detection.Find(c.ids[t]);
      if (s == nullptr || s->status != SightingStatus::kTriangulated) continue;
      const Eigen::Vector3d p_BT = scene.targets[t].X_BT.translation();
      const double z = (c.rig.X_BC0.inverse() * p_BT).z();
      sum_sq += std::pow((s->p_BT - p_BT).norm() / z, 2);
      ++a.sightings;
    }
  }
  a.rms_depth_ratio = std::sqrt(sum_sq / std::max(1, a.sightings));
  return a;
}

class StereoAccuracy : public ::testing::TestWithParam<RigCase> {};

TEST_P(StereoAccuracy, CleanImagesWithinTwoPermilleOfDepth) {
  const Accuracy a = Measure(GetParam(), 0, 0, 12);
  EXPECT_GE(a.sightings, a.expected * 99 / 100) << "detection rate where fully visible";
  EXPECT_GE(a.expected, 20) << "the cases must keep both tags in view";
  EXPECT_LE(a.rms_depth_ratio, 0.002) << GetParam().name;
  RecordProperty("rms_depth_ratio", std::to_string(a.rms_depth_ratio));
}

TEST_P(StereoAccuracy, MildNoiseAndBlurWithinTwoPermilleOfDepth) {
  const Accuracy a = Measure(GetParam(), 2, 0.5, 12);
  EXPECT_GE(a.sightings, a.expected * 99 / 100);
  EXPECT_LE(a.rms_depth_ratio, 0.002) << GetParam().name;
  RecordProperty("rms_depth_ratio", std::to_string(a.rms_depth_ratio));
}

TEST_P(StereoAccuracy, HeavyNoiseAndBlurWithinFivePermilleOfDepth) {
  const Accuracy a = Measure(GetParam(), 8, 1.2, 12);
  EXPECT_GE(a.sightings, a.expected * 95 / 100);
  EXPECT_LE(a.rms_depth_ratio, 0.005) << GetParam().name;
  RecordProperty("rms_depth_ratio", std::to_string(a.rms_depth_ratio));
}

INSTANTIATE_TEST_SUITE_P(Rigs, StereoAccuracy, ::testing::ValuesIn(RigCases()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// One rendered frame of the default rig with target 0 straight ahead.
struct OneFrame {
  RigCase c = RigCases()[0];
  robot_sim::Scene scene;
  datasets::StereoFrame frame;
};

OneFrame Render(const Eigen::Isometry3d& X_C0T, int id = 0) {
  OneFrame f;
  f.scene.targets.push_back({id, f.c.rig.X_BC0 * X_C0T});
  robot_sim::RenderSettings look;
  robot_sim::StereoRenderer renderer(f.c.rig, look, robot_sim::Background{});
  const robot_sim::StereoView view = renderer.Render(f.scene, 1);
  f.frame.left = view.left.image;
  f.frame.right = view.right.image;
  return f;
}

Eigen::Isometry3d Ahead(double x, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, 0, z);
  return X;
}

TEST(StereoTagDetector, TagSeenInOneEyeOnlyIsReportedAndNotTriangulated) {
  // Near the left image's left edge: the right camera (6.5 cm to the right) cannot see it.
  OneFrame f = Render(Ahead(-0.355, 0.6));
  StereoTagDetector detector(f.c.rig, Targets(f.c));
  const StereoDetection d = detector.Detect(f.frame);
  const TagSighting* s = d.Find(0);
  ASSERT_NE(s, nullptr) << "the left eye sees the tag";
  EXPECT_EQ(s->status, SightingStatus::kLeftOnly) << SightingStatusName(s->status);
  EXPECT_TRUE(s->seen[0]);
  EXPECT_FALSE(s->seen[1]);
  EXPECT_EQ(SightingStatusName(s->status), "left_only");
}

TEST(StereoTagDetector, SwappedEyesGiveNegativeDepth) {
  OneFrame f = Render(Ahead(0, 0.8));
  std::swap(f.frame.left, f.frame.right);  // the disparity changes sign
  StereoTagDetector detector(f.c.rig, Targets(f.c));
  const StereoDetection d = detector.Detect(f.frame);
  const TagSighting* s = d.Find(0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->status, SightingStatus::kNegativeDepth) << SightingStatusName(s->status);
}

TEST(StereoTagDetector, VerticallyShiftedRightImageFailsTheEpipolarCheck) {
  OneFrame f = Render(Ahead(0, 0.8));
  cv::Mat shifted(f.frame.right.size(), CV_8UC1, cv::Scalar(128));
  f.frame.right(cv::Rect(0, 0, 640, 470)).copyTo(shifted(cv::Rect(0, 10, 640, 470)));
  f.frame.right = shifted;
  StereoTagDetector detector(f.c.rig, Targets(f.c));
  const StereoDetection d = detector.Detect(f.frame);
  const TagSighting* s = d.Find(0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->status, SightingStatus::kEpipolarMismatch) << SightingStatusName(s->status);
  EXPECT_GT(s->epipolar_error_px, 8.0);
}

TEST(StereoTagDetector, TargetBeyondTheConfiguredRangeIsRejected) {
  OneFrame f = Render(Ahead(0, 1.2));
  StereoTagDetectorSettings settings;
  settings.max_depth_m = 1.0;
  StereoTagDetector detector(f.c.rig, Targets(f.c), settings);
  const StereoDetection d = detector.Detect(f.frame);
  const TagSighting* s = d.Find(0);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->status, SightingStatus::kOutOfRange);
  EXPECT_NEAR(s->depth_m, 1.2, 0.01);
}

TEST(StereoTagDetector, IdsNotInTargetsAreIgnoredAndWeakDecodesFiltered) {
  OneFrame f = Render(Ahead(0, 0.8), /*id=*/9);
  StereoTagDetector detector(f.c.rig, Targets(f.c));
  const StereoDetection d = detector.Detect(f.frame);
  EXPECT_TRUE(d.sightings.empty()) << "id 9 is not a target";
  EXPECT_EQ(d.ignored_detections, 2) << "one per eye";
  OneFrame g = Render(Ahead(0, 0.8), 0);
  StereoTagDetectorSettings strict;
  strict.min_decision_margin = 1000;
  StereoTagDetector picky(g.c.rig, Targets(g.c), strict);
  const StereoDetection weak = picky.Detect(g.frame);
  EXPECT_TRUE(weak.sightings.empty());
  EXPECT_EQ(weak.weak_detections, 2);
}

// libapriltag's decode table stops at the corrected bits the detector keeps (a 2-bit table is
// 18x larger), and the tag is found as before.
TEST(StereoTagDetector, DecodeTableStopsAtTheCorrectedBitsItKeeps) {
  OneFrame f = Render(Ahead(0, 0.8), 0);
  for (const int keep : {0, 1}) {
    StereoTagDetectorSettings settings;
    settings.max_hamming = keep;
    StereoTagDetector detector(f.c.rig, Targets(f.c), settings);
    EXPECT_EQ(detector.settings().detector.max_hamming, keep);
    const StereoDetection d = detector.Detect(f.frame);
    const TagSighting* s = d.Find(0);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->status, SightingStatus::kTriangulated);
  }
  StereoTagDetectorSettings lenient;
  lenient.max_hamming = 3;  // more than libapriltag's 2 of the detector settings: those stay
  EXPECT_EQ(StereoTagDetector(f.c.rig, Targets(f.c), lenient).settings().detector.max_hamming, 2);
}

TEST(StereoTagDetector, WindowsFindTheSameTagAsTheFullFrame) {
  OneFrame f = Render(Ahead(0.1, 0.7));
  StereoTagDetector detector(f.c.rig, Targets(f.c));
  const StereoDetection full_detection = detector.Detect(f.frame);
  ASSERT_NE(full_detection.Find(0), nullptr);
  const TagSighting full = *full_detection.Find(0);
  ASSERT_EQ(full.status, SightingStatus::kTriangulated);
  std::array<std::vector<cv::Rect>, 2> windows;
  for (int e = 0; e < 2; ++e) {
    cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>{
        cv::Point2f(full.corners_px[e][0].x(), full.corners_px[e][0].y()),
        cv::Point2f(full.corners_px[e][2].x(), full.corners_px[e][2].y())});
    box.x -= 24;
    box.y -= 24;
    box.width += 48;
    box.height += 48;
    windows[e].push_back(box);
  }
  const StereoDetection roi = detector.Detect(f.frame, {windows[0], windows[1]});
  EXPECT_FALSE(roi.full_frame);
  const TagSighting* s = roi.Find(0);
  ASSERT_NE(s, nullptr);
  ASSERT_EQ(s->status, SightingStatus::kTriangulated);
  EXPECT_LT((s->p_BT - full.p_BT).norm(), 2e-4) << "window and full frame must agree";
}

TEST(StereoTagDetector, CoarselyDecimatedWindowsGiveTheFullFrameSighting) {
  OneFrame f = Render(Ahead(-0.05, 0.55));
  StereoTagDetector detector(f.c.rig, Targets(f.c));
  const StereoDetection full_detection = detector.Detect(f.frame);
  ASSERT_NE(full_detection.Find(0), nullptr);
  const TagSighting full = *full_detection.Find(0);
  ASSERT_EQ(full.status, SightingStatus::kTriangulated);
  for (const float decimate : {3.0f, 4.0f}) {
    std::array<std::vector<SearchWindow>, 2> windows;
    for (int e = 0; e < 2; ++e) {
      cv::Rect box = cv::boundingRect(std::vector<cv::Point2f>{
          cv::Point2f(full.corners_px[e][0].x(), full.corners_px[e][0].y()),
          cv::Point2f(full.corners_px[e][2].x(), full.corners_px[e][2].y())});
      box -= cv::Point(32, 32);
      box += cv::Size(64, 64);
      windows[e].push_back({box, decimate});
    }
    const StereoDetection roi = detector.Detect(f.frame, {windows[0], windows[1]});
    const TagSighting* s = roi.Find(0);
    ASSERT_NE(s, nullptr) << "decimation " << decimate;
    ASSERT_EQ(s->status, SightingStatus::kTriangulated) << "decimation " << decimate;
    // The refined corners do not depend on where libapriltag's quad started them.
    EXPECT_LT((s->p_BT - full.p_BT).norm(), 2e-4) << "decimation " << decimate;
  }
}

// `track --decimate 1e9` and a run config's quad_decimate reach libapriltag through these
// settings; so do ROI windows at up to max_roi_decimate.
TEST(StereoTagDetector, DecimationLibapriltagWouldOverrunIsRejectedByName) {
  const auto message = [](auto validate) {
    try {
      validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  StereoTagDetectorSettings detection;
  detection.detector.quad_decimate = 1e9f;
  EXPECT_NE(message([&] { ValidateStereoTagDetectorSettings(detection); })
                .find("quad_decimate: " + std::to_string(1e9f) + " must be in 1..32"),
            std::string::npos);
  TargetPerceptionSettings perception;
  perception.max_roi_decimate = 33;
  EXPECT_NE(message([&] { ValidateTargetPerceptionSettings(perception); })
                .find("max_roi_decimate: 33 must be in 1..32"),
            std::string::npos);
  perception.max_roi_decimate = 32;
  EXPECT_EQ(message([&] { ValidateTargetPerceptionSettings(perception); }), "accepted");
}

// `track --max-hamming 9` was accepted while `detect --max-hamming 9` was rejected.
TEST(StereoTagDetector, MaxHammingHasTheDetectorsRange) {
  for (const int bad : {9, 4, -1}) {
    StereoTagDetectorSettings settings;
    settings.max_hamming = bad;
    try {
      ValidateStereoTagDetectorSettings(settings);
      ADD_FAILURE() << "max_hamming " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("max_hamming: " + std::to_string(bad) + " must be in 0..3"),
                std::string::npos)
          << e.what();
    }
  }
  StereoTagDetectorSettings lenient;
  lenient.max_hamming = 3;
  EXPECT_NO_THROW(ValidateStereoTagDetectorSettings(lenient));
}

}  // namespace
}  // namespace pointguard::perception
