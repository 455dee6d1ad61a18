#include "pointguard/perception/corner_refinement.h"

#include <gtest/gtest.h>

#include "pointguard/calibration/apriltag_detector.h"
#include "synthetic_tag_image.h"

namespace pointguard::perception {
namespace {

using testing::TagPose;
using testing::TestCamera;

struct Errors {
  double detector_rms_px = 0, refined_rms_px = 0;
  int images = 0;
};

Errors CornerErrors(const calibration::CameraModel& camera, const testing::TagImageSettings& look) {
  const calibration::TagFamily family("tag36h11");
  calibration::AprilTagDetector detector;
  const double size = 0.1;
  Errors errors;
  double det_sq = 0, ref_sq = 0;
  int corners = 0;
  const Eigen::Isometry3d poses[] = {TagPose(0, 0, 0.6, 0.2, -0.3, 0.1),
                                     TagPose(0.25, -0.15, 0.9, -0.4, 0.2, 0.7),
                                     TagPose(-0.35, 0.2, 1.0, 0.5, 0.4, -0.4),
                                     TagPose(0.4, 0.3, 1.3, 0.1, -0.6, 2.0),
                                     TagPose(-0.1, -0.3, 0.8, -0.3, -0.3, -2.5)};
  for (const Eigen::Isometry3d& X_CT : poses) {
    const cv::Mat image = testing::RenderTag(camera, X_CT, family, 17, size, look);
    const auto detections = detector.Detect(image);
    EXPECT_EQ(detections.size(), 1u) << "expected the rendered tag at " << X_CT.translation().transpose();
    if (detections.size() != 1) continue;
    const Corners2d truth = testing::TrueCorners(camera, X_CT, size);
    const RefinedCorners refined = RefineTagCorners(image, camera, detections[0].corners_px, 8);
    EXPECT_EQ(refined.refined_edges, 4);
    for (int k = 0; k < 4; ++k) {
      det_sq += (detections[0].corners_px[k] - truth[k]).squaredNorm();
      ref_sq += (refined.px[k] - truth[k]).squaredNorm();
      EXPECT_LT((camera.PixelToNormalized(refined.px[k]) - refined.xy[k]).norm(), 1e-9);
      ++corners;
    }
    ++errors.images;
  }
  errors.detector_rms_px = std::sqrt(det_sq / std::max(corners, 1));
  errors.refined_rms_px = std::sqrt(ref_sq / std::max(corners, 1));
  return errors;
}

TEST(CornerRefinement, CleanImagesGiveCornersWithinTwentiethOfAPixel) {
  const Errors e = CornerErrors(TestCamera(0, 0), {});
  EXPECT_EQ(e.images, 5);
  EXPECT_LT(e.refined_rms_px, 0.05) << "detector rms " << e.detector_rms_px;
  EXPECT_LT(e.refined_rms_px, e.detector_rms_px / 2);
}

TEST(CornerRefinement, StrongBarrelDistortionIsFittedInUndistortedCoordinates) {
  const Errors e = CornerErrors(TestCamera(-0.28, 0.07), {});
  EXPECT_EQ(e.images, 5);
  EXPECT_LT(e.refined_rms_px, 0.05) << "detector rms " << e.detector_rms_px;
}

TEST(CornerRefinement, NoiseAndBlurKeepCornersWithinATenthOfAPixel) {
  testing::TagImageSettings look;
  look.blur_sigma_px = 1.0;
  look.noise_sigma = 6;
  const Errors e = CornerErrors(TestCamera(-0.28, 0.07), look);
  EXPECT_EQ(e.images, 5);
  EXPECT_LT(e.refined_rms_px, 0.1) << "detector rms " << e.detector_rms_px;
}

TEST(CornerRefinement, DisabledOrTinyTagsKeepTheDetectorCorners) {
  const calibration::CameraModel camera = TestCamera(-0.2, 0);
  const Corners2d corners = {Eigen::Vector2d(100, 108), Eigen::Vector2d(108, 108),
                             Eigen::Vector2d(108, 100), Eigen::Vector2d(100, 100)};
  const cv::Mat image(480, 640, CV_8UC1, cv::Scalar(128));
  const RefinedCorners tiny = RefineTagCorners(image, camera, corners, 8);
  EXPECT_EQ(tiny.refined_edges, 0) << "a 1-pixel cell leaves no band to fit";
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(tiny.px[k], corners[k]);
    EXPECT_LT((tiny.xy[k] - camera.PixelToNormalized(corners[k])).norm(), 1e-12);
  }
  CornerRefinementSettings off;
  off.enabled = false;
  EXPECT_EQ(RefineTagCorners(image, camera, corners, 8, off).refined_edges, 0);
}

TEST(UndistortedPixelMap, MatchesTheCameraUndistortionEverywhere) {
  const calibration::CameraModel camera = TestCamera(-0.28, 0.07);
  UndistortedPixelMap map(camera);
  double worst_px = 0;
  for (int y = 0; y < camera.height_px; y += 7) {
    for (int x = 0; x < camera.width_px; x += 5) {
      const Eigen::Vector2d direct = camera.PixelToNormalized(Eigen::Vector2d(x, y));
      worst_px = std::max(worst_px, (map.At(x, y) - direct).norm() * camera.fu);
    }
  }
  EXPECT_LT(worst_px, 1e-4) << "float storage must stay far below corner noise";
  // The image corner, the last tile's last pixel.
  EXPECT_LT((map.At(camera.width_px - 1, camera.height_px - 1) -
             camera.PixelToNormalized(Eigen::Vector2d(camera.width_px - 1, camera.height_px - 1)))
                    .norm() * camera.fu,
            1e-4);
}

TEST(CornerRefinement, PixelMapGivesTheDirectUndistortionsCorners) {
  const calibration::CameraModel camera = TestCamera(-0.28, 0.07);
  const calibration::TagFamily family("tag36h11");
  testing::TagImageSettings look;
  look.noise_sigma = 2;
  look.blur_sigma_px = 0.5;
  const Eigen::Isometry3d X_CT = TagPose(0.25, -0.15, 0.9, -0.4, 0.2, 0.7);
  const cv::Mat image = testing::RenderTag(camera, X_CT, family, 5, 0.1, look);
  calibration::AprilTagDetector detector;
  const auto detections = detector.Detect(image);
  ASSERT_EQ(detections.size(), 1u);
  UndistortedPixelMap map(camera);
  const RefinedCorners direct = RefineTagCorners(image, camera, detections[0].corners_px, 8);
  const RefinedCorners cached = RefineTagCorners(image, map, detections[0].corners_px, 8);
  EXPECT_EQ(cached.refined_edges, 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((cached.px[k] - direct.px[k]).norm(), 2e-3) << "corner " << k;
  }
}

}  // namespace
}  // namespace pointguard::perception
