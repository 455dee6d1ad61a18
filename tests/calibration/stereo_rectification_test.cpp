#include "pointguard/calibration/stereo_rectification.h"

#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace pointguard::calibration {
namespace {

StereoRig DistortedRig() {
  StereoRig rig;
  for (CameraModel* camera : {&rig.cam0, &rig.cam1}) {
    camera->width_px = 752;
    camera->height_px = 480;
    camera->fu = 458.6;
    camera->fv = 457.3;
    camera->cu = 367.2;
    camera->cv = 248.4;
    camera->distortion = {-0.28, 0.074, 0.0002, 1.8e-5};
  }
  rig.cam1.fu = 457.6;
  rig.cam1.cu = 379.9;
  rig.cam1.distortion = {-0.284, 0.074, -0.0001, -3.5e-5};
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = (Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(-0.004, Eigen::Vector3d::UnitX())).toRotationMatrix();
  X_C0C1.translation() = Eigen::Vector3d(0.11, -0.0004, 0.0008);
  rig.X_BC1 = X_C0C1;
  return rig;
}

TEST(StereoRectification, ExactProjectionsLandOnTheSameRow) {
  const StereoRig rig = DistortedRig();
  const StereoRectification rectification = RectifyStereo(rig);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-1.5, 1.5), depth(1.0, 10.0);
  std::vector<Eigen::Vector2d> uv0, uv1;
  while (uv0.size() < 300) {
    const Eigen::Vector3d p_C0(lateral(rng), lateral(rng) * 0.6, depth(rng));
    const auto a = rig.cam0.Project(p_C0);
    const auto b = rig.cam1.Project(rig.X_C0C1().inverse() * p_C0);
    if (!a || !b || !rig.cam0.InImage(*a) || !rig.cam1.InImage(*b)) continue;
    uv0.push_back(*a);
    uv1.push_back(*b);
  }
  EXPECT_LT(RectifiedEpipolarErrorPx(rig, rectification, uv0, uv1), 1e-6)
      << "a perfect rig has no vertical disparity after rectification";
  // Disparity is f * B / z along the rectified rows, positive for points in front.
  const Eigen::Vector2d r0 = RectifyPixel(rig.cam0, rectification.R0, rectification.P0, uv0[0]);
  const Eigen::Vector2d r1 = RectifyPixel(rig.cam1, rectification.R1, rectification.P1, uv1[0]);
  EXPECT_GT(r0.x() - r1.x(), 0.0);
  EXPECT_NEAR(rectification.P1(0, 3), -rectification.P1(0, 0) * rig.BaselineM(), 1e-9);
}

TEST(StereoRectification, RectifyPixelAgreesWithCvUndistortPoints) {
  const StereoRig rig = DistortedRig();
  const StereoRectification rectification = RectifyStereo(rig, 0.5);
  std::vector<cv::Point2d> pixels;
  for (double u = 20; u < 740; u += 60) {
    for (double v = 20; v < 470; v += 45) pixels.emplace_back(u, v);
  }
  std::vector<cv::Point2d> expected;
  cv::undistortPoints(pixels, expected, rig.cam1.K(), rig.cam1.D(), rectification.R1,
                      rectification.P1,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-15));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d r =
        RectifyPixel(rig.cam1, rectification.R1, rectification.P1, {pixels[i].x, pixels[i].y});
    EXPECT_NEAR(r.x(), expected[i].x, 1e-6) << "pixel " << pixels[i];
    EXPECT_NEAR(r.y(), expected[i].y, 1e-6) << "pixel " << pixels[i];
  }
}

TEST(StereoRectification, RectifierMovesAPixelWhereRectifyPixelSays) {
  const StereoRig rig = DistortedRig();
  const StereoRectification rectification = RectifyStereo(rig);
  const StereoRectifier rectifier(rig, rectification);
  cv::Mat raw0(480, 752, CV_8UC1, cv::Scalar(0)), raw1 = raw0.clone();
  cv::circle(raw0, cv::Point(200, 150), 3, cv::Scalar(255), cv::FILLED);
  cv::Mat rectified0, rectified1;
  rectifier.Rectify(raw0, raw1, rectified0, rectified1);
  const cv::Moments m = cv::moments(rectified0);
  const Eigen::Vector2d expected = RectifyPixel(rig.cam0, rectification.R0, rectification.P0, {200, 150});
  EXPECT_NEAR(m.m10 / m.m00, expected.x(), 0.3);
  EXPECT_NEAR(m.m01 / m.m00, expected.y(), 0.3);
}

}  // namespace
}  // namespace pointguard::calibration
