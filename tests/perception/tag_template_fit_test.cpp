#include "pointguard/perception/tag_template_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "pointguard/calibration/apriltag_detector.h"
#include "synthetic_tag_image.h"

namespace pointguard::perception {
namespace {

using testing::TagPose;
using testing::TestCamera;

struct TemplateFitErrors {
  double start_rms_px = 0, fitted_rms_px = 0, worst_px = 0;
  int fitted = 0, tags = 0;
};

// 7 cm tags from 11 to 16 px across, tilted and rotated, anywhere in the image; the fit starts
// from the true corners moved by up to `start_error_px` (a detector's error at this size).
TemplateFitErrors FitErrors(const calibration::CameraModel& camera, const testing::TagImageSettings& look,
                 double start_error_px) {
  const calibration::TagFamily family("tag36h11");
  UndistortedPixelMap map(camera);
  const double size = 0.07;
  const Eigen::Isometry3d poses[] = {TagPose(0.0, 0.0, 2.0, 0.2, -0.3, 0.1),  TagPose(0.5, -0.4, 2.4, -0.4, 0.2, 0.7),
                                     TagPose(-0.6, 0.3, 2.8, 0.5, 0.4, -0.4), TagPose(0.3, 0.35, 2.2, 0.1, -0.6, 2.0),
                                     TagPose(-0.2, -0.3, 2.9, -0.3, -0.3, -2.5), TagPose(0.05, 0.1, 2.6, 0.0, 0.0, 0.0)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset(-start_error_px, start_error_px);
  TemplateFitErrors errors;
  double start_sq = 0, fitted_sq = 0;
  int id = 3;
  for (const Eigen::Isometry3d& X_CT : poses) {
    id += 40;
    const cv::Mat image = testing::RenderTag(camera, X_CT, family, id, size, look);
    const Corners2d truth = testing::TrueCorners(camera, X_CT, size);
    Corners2d start = truth;
    for (auto& corner : start) corner += Eigen::Vector2d(offset(rng), offset(rng));
    const RefinedCorners fit = FitTagTemplate(image, map, start, TagTemplate(family.Bitmap(id), 8));
    ++errors.tags;
    errors.fitted += fit.refined_edges == 4 ? 1 : 0;
    for (int k = 0; k < 4; ++k) {
      start_sq += (start[k] - truth[k]).squaredNorm();
      fitted_sq += (fit.px[k] - truth[k]).squaredNorm();
      errors.worst_px = std::max(errors.worst_px, (fit.px[k] - truth[k]).norm());
      EXPECT_LT((camera.PixelToNormalized(fit.px[k]) - fit.xy[k]).norm(), 1e-9);
    }
  }
  errors.start_rms_px = std::sqrt(start_sq / (4 * errors.tags));
  errors.fitted_rms_px = std::sqrt(fitted_sq / (4 * errors.tags));
  return errors;
}

// The bounds hold with a margin of about 1.4 over what the fit gives here (0.028, 0.057 and
// 0.025 px rms from 0.24 px): the residual is the model's, one logistic step for the blur of
// both the optics and the pixel's area, against this renderer's box-sampled pixels and OpenCV's
// 3-tap sampled Gaussian (its rms residual is 3-6 grey levels of 200).
TEST(TagTemplateFit, CleanSmallTagsGiveCornersWithinTwentyFifthOfAPixel) {
  testing::TagImageSettings look;
  look.blur_sigma_px = 0.5;
  const TemplateFitErrors errors = FitErrors(TestCamera(-0.05, 0), look, 0.3);
  EXPECT_EQ(errors.fitted, errors.tags);
  EXPECT_LT(errors.fitted_rms_px, 0.04) << "from " << errors.start_rms_px << " px";
  EXPECT_LT(errors.worst_px, 0.08);
}

TEST(TagTemplateFit, NoiseAndBlurKeepSmallTagCornersWithinTwelfthOfAPixel) {
  testing::TagImageSettings look;
  look.blur_sigma_px = 0.8;
  look.noise_sigma = 2;
  const TemplateFitErrors errors = FitErrors(TestCamera(-0.05, 0), look, 0.3);
  EXPECT_EQ(errors.fitted, errors.tags);
  EXPECT_LT(errors.fitted_rms_px, 0.08) << "from " << errors.start_rms_px << " px";
}

TEST(TagTemplateFit, StrongBarrelDistortionIsFittedInUndistortedCoordinates) {
  testing::TagImageSettings look;
  look.blur_sigma_px = 0.5;
  const TemplateFitErrors errors = FitErrors(TestCamera(-0.28, 0.07), look, 0.3);
  EXPECT_EQ(errors.fitted, errors.tags);
  EXPECT_LT(errors.fitted_rms_px, 0.04) << "from " << errors.start_rms_px << " px";
}

TEST(TagTemplateFit, WithoutATagTheDetectorsCornersAreKept) {
  const calibration::CameraModel camera = TestCamera(-0.05, 0);
  const calibration::TagFamily family("tag36h11");
  UndistortedPixelMap map(camera);
  const cv::Mat blank(camera.height_px, camera.width_px, CV_8UC1, cv::Scalar(128));
  const Corners2d start{Eigen::Vector2d(300, 250), Eigen::Vector2d(312, 250), Eigen::Vector2d(312, 238),
                        Eigen::Vector2d(300, 238)};
  const RefinedCorners fit = FitTagTemplate(blank, map, start, TagTemplate(family.Bitmap(0), 8));
  EXPECT_EQ(fit.refined_edges, 0);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(fit.px[k], start[k]);
}

TEST(TagTemplateFit, ABitmapThatIsNotSquareIsRefusedWithItsSize) {
  try {
    TagTemplate(cv::Mat(10, 9, CV_8UC1, cv::Scalar(0)), 8);
    FAIL() << "a 9x10 bitmap was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("9x10"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pointguard::perception
