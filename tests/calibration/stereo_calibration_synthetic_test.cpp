// Acceptance on synthetic data: board views rendered with a known rig (distortion
// included, anti-aliased) must give the rig back.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/calibration/stereo_calibration.h"
#include "support/scratch_dir.h"
#include "synthetic_views.h"

namespace pointguard::calibration {
namespace {

using pointguard::testing::ScratchDir;
using testing::SyntheticBoardCamera;

StereoRig TrueRig() {
  StereoRig rig;
  rig.cam0.width_px = rig.cam1.width_px = 640;
  rig.cam0.height_px = rig.cam1.height_px = 480;
  rig.cam0.fu = 521.0;
  rig.cam0.fv = 519.5;
  rig.cam0.cu = 323.4;
  rig.cam0.cv = 236.8;
  rig.cam0.distortion = {-0.12, 0.05, 0.0008, -0.0005};
  rig.cam1.fu = 516.2;
  rig.cam1.fv = 517.0;
  rig.cam1.cu = 316.1;
  rig.cam1.cv = 244.3;
  rig.cam1.distortion = {-0.10, 0.03, -0.0004, 0.0006};
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = (Eigen::AngleAxisd(0.015, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(-0.008, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.004, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  X_C0C1.translation() = Eigen::Vector3d(0.12, 0.0015, -0.001);
  rig.X_BC1 = X_C0C1;
  return rig;
}

// Renders `count` pairs of board views seen whole by both cameras into dir.
std::vector<StereoImagePair> RenderPairs(const CalibrationBoard& board, const StereoRig& rig,
                                         double texture_px_per_unit, int count,
                                         const ScratchDir& dir) {
  const SyntheticBoardCamera left(board, rig.cam0, texture_px_per_unit);
  const SyntheticBoardCamera right(board, rig.cam1, texture_px_per_unit);
  cv::Point3f centre_M(0, 0, 0);
  for (const cv::Point3f& p : board.points()) centre_M += p;
  centre_M *= 1.0f / static_cast<float>(board.points().size());
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> tilt(-0.6, 0.6), roll(-0.3, 0.3);
  std::uniform_real_distribution<double> lateral(-0.15, 0.25), vertical(-0.12, 0.12), depth(0.5, 0.9);
  cv::RNG noise(7);
  std::vector<StereoImagePair> pairs;
  for (int attempt = 0; attempt < 2000 && static_cast<int>(pairs.size()) < count; ++attempt) {
    Eigen::Isometry3d X_C0M = Eigen::Isometry3d::Identity();
    X_C0M.linear() = (Eigen::AngleAxisd(roll(rng), Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY())).toRotationMatrix();
    const Eigen::Vector3d p_C0(lateral(rng), vertical(rng), depth(rng));
    X_C0M.translation() = p_C0 - X_C0M.linear() * Eigen::Vector3d(centre_M.x, centre_M.y, 0);
    const Eigen::Isometry3d X_C1M = rig.X_C0C1().inverse() * X_C0M;
    if (!left.SeesWholeBoard(X_C0M, 15) || !right.SeesWholeBoard(X_C1M, 15)) continue;
    const std::string index = std::to_string(pairs.size());
    StereoImagePair pair{dir / ("left" + index + ".png"), dir / ("right" + index + ".png")};
    cv::imwrite(pair.left.string(), left.Render(X_C0M, 1.5, noise));
    cv::imwrite(pair.right.string(), right.Render(X_C1M, 1.5, noise));
    pairs.push_back(pair);
  }
  EXPECT_EQ(static_cast<int>(pairs.size()), count) << "enough random poses must see the whole board";
  return pairs;
}

void ExpectRigRecovered(const StereoRig& truth, const StereoCalibrationResult& result) {
  const auto check_camera = [](const char* name, const CameraModel& t, const CameraModel& c) {
    std::printf("%s: fu %.3f (true %.3f) fv %.3f (%.3f) cu %.3f (%.3f) cv %.3f (%.3f)\n", name, c.fu,
                t.fu, c.fv, t.fv, c.cu, t.cu, c.cv, t.cv);
    EXPECT_NEAR(c.fu, t.fu, 0.005 * t.fu) << name << " fu must be within 0.5%";
    EXPECT_NEAR(c.fv, t.fv, 0.005 * t.fv) << name << " fv must be within 0.5%";
    EXPECT_NEAR(c.cu, t.cu, 2.0) << name << " cu must be within 2 px";
    EXPECT_NEAR(c.cv, t.cv, 2.0) << name << " cv must be within 2 px";
  };
  check_camera("cam0", truth.cam0, result.rig.cam0);
  check_camera("cam1", truth.cam1, result.rig.cam1);
  std::printf("baseline %.5f (true %.5f), rms %.3f px, rectified epipolar %.3f px, %d views\n",
              result.baseline, truth.BaselineM(), result.rms_px, result.rectified_epipolar_px,
              result.views_used);
  EXPECT_NEAR(result.baseline, truth.BaselineM(), 0.005 * truth.BaselineM())
      << "baseline must be within 0.5%";
  const Eigen::AngleAxisd rotation_error(truth.X_C0C1().linear().transpose() *
                                         result.rig.X_C0C1().linear());
  EXPECT_LT(rotation_error.angle(), 0.002) << "the relative rotation must be within 2 mrad";
}

TEST(StereoCalibrationSynthetic, ChessboardViewsGiveTheTrueRigBack) {
  ScratchDir dir;
  const StereoRig truth = TrueRig();
  const CalibrationBoard board(ChessboardSpec{9, 6, 0.03});
  const auto pairs = RenderPairs(board, truth, 200 / 0.03, 14, dir);
  const StereoCalibrationResult result = CalibrateStereo(board, DetectBoardInPairs(board, pairs));
  EXPECT_EQ(result.views_used, 14) << "no clean synthetic view is an outlier";
  ExpectRigRecovered(truth, result);
}

TEST(StereoCalibrationSynthetic, AprilGridViewsGiveTheTrueRigBack) {
  ScratchDir dir;
  const StereoRig truth = TrueRig();
  const CalibrationBoard board(AprilGridSpec{"tag36h11", 6, 5, 0.035, 0.0105, 0});
  const auto pairs = RenderPairs(board, truth, 160 / 0.035, 14, dir);
  const StereoCalibrationResult result = CalibrateStereo(board, DetectBoardInPairs(board, pairs));
  EXPECT_GE(result.views_used, 12);
  ExpectRigRecovered(truth, result);
}

}  // namespace
}  // namespace pointguard::calibration
