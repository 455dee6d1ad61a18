// Acceptance on real data: OpenCV's own stereo chessboard pairs (opencv-doc), 640x480,
// 9x6 inner corners, pairs 01..14 without 10.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "pointguard/calibration/stereo_calibration.h"

namespace pointguard::calibration {
namespace {

const std::filesystem::path kOpenCvData = "/usr/share/doc/opencv-doc/examples/data";

std::vector<StereoImagePair> OpenCvStereoPairs() {
  std::vector<StereoImagePair> pairs;
  for (int i = 1; i <= 14; ++i) {
    if (i == 10) continue;
    char left[32], right[32];
    std::snprintf(left, sizeof left, "left%02d.jpg", i);
    std::snprintf(right, sizeof right, "right%02d.jpg", i);
    pairs.push_back({kOpenCvData / left, kOpenCvData / right});
  }
  return pairs;
}

TEST(StereoCalibrationReal, OpenCvStereoSetMeetsTheAcceptanceGoals) {
  const CalibrationBoard board(ChessboardSpec{9, 6, 1.0});  // lengths in squares
  const DetectedViews detected = DetectBoardInPairs(board, OpenCvStereoPairs());
  ASSERT_EQ(detected.image_size, cv::Size(640, 480));
  const StereoCalibrationResult result = CalibrateStereo(board, detected);
  for (const StereoViewReport& view : result.views) {
    std::printf("  %s %s: used %d rms %.3f (%.3f / %.3f) px %s\n", view.files.left.filename().c_str(),
                view.files.right.filename().c_str(), view.used, view.rms_px, view.rms_left_px,
                view.rms_right_px, view.drop_reason.c_str());
  }
  std::printf("stereo rms %.4f px (mono %.4f / %.4f), rectified epipolar %.4f px, baseline %.4f squares, %d views\n",
              result.rms_px, result.rms_left_mono_px, result.rms_right_mono_px,
              result.rectified_epipolar_px, result.baseline, result.views_used);
  EXPECT_LE(result.rms_px, 0.45) << "stereo RMS goal: 0.45 px or less";
  EXPECT_NEAR(result.baseline, 3.34, 0.01 * 3.34) << "baseline goal: 3.34 squares within 1%";
  EXPECT_LT(result.rectified_epipolar_px, 0.445)
      << "rectified epipolar error goal: below OpenCV's stereo_calib sample (0.445 px)";
}

}  // namespace
}  // namespace pointguard::calibration
