#include "pointguard/calibration/camera_model.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace pointguard::calibration {
namespace {

// A 752x480 camera with EuRoC cam0's strong barrel distortion.
CameraModel EurocLikeCamera() {
  CameraModel camera;
  camera.width_px = 752;
  camera.height_px = 480;
  camera.fu = 458.654;
  camera.fv = 457.296;
  camera.cu = 367.215;
  camera.cv = 248.375;
  camera.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  return camera;
}

Eigen::Isometry3d RandomRigPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-0.2, 0.2);
  std::uniform_real_distribution<double> baseline(0.03, 0.5);
  std::uniform_real_distribution<double> offset(-0.02, 0.02);
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix();
  X_C0C1.translation() = Eigen::Vector3d(baseline(rng), offset(rng), offset(rng));
  return X_C0C1;
}

TEST(CameraModel, ProjectionMatchesCvProjectPoints) {
  const CameraModel camera = EurocLikeCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lateral(-1.5, 1.5);
  std::uniform_real_distribution<double> depth(0.5, 10.0);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 500; ++i) points.emplace_back(lateral(rng), lateral(rng) * 0.7, depth(rng));
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d::zeros(), cv::Vec3d::zeros(), camera.K(), camera.D(),
                    expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto uv = camera.Project({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(uv.has_value()) << "a point in front of the camera must project";
    EXPECT_NEAR(uv->x(), expected[i].x, 1e-9) << "u of point " << i << " differs from OpenCV";
    EXPECT_NEAR(uv->y(), expected[i].y, 1e-9) << "v of point " << i << " differs from OpenCV";
  }
}

TEST(CameraModel, PointsOnOrBehindTheCameraPlaneDoNotProject) {
  const CameraModel camera = EurocLikeCamera();
  EXPECT_FALSE(camera.Project({0.1, 0.2, 0.0}).has_value());
  EXPECT_FALSE(camera.Project({0.1, 0.2, -1.0}).has_value());
  EXPECT_TRUE(camera.Project({0.1, 0.2, 1e-6}).has_value());
}

TEST(CameraModel, PixelToNormalizedInvertsNormalizedToPixelInsideTheImage) {
  const CameraModel camera = EurocLikeCamera();
  int checked = 0;
  for (double u = 0; u <= camera.width_px; u += 8) {
    for (double v = 0; v <= camera.height_px; v += 8) {
      const Eigen::Vector2d uv(u, v);
      const Eigen::Vector2d xy = camera.PixelToNormalized(uv);
      const Eigen::Vector2d uv_back = camera.NormalizedToPixel(xy);
      // 1e-10 normalised is 5e-8 px at this focal length.
      ASSERT_LT((uv_back - uv).norm(), 1e-10 * camera.fu)
          << "pixel (" << u << ", " << v << ") must map back onto itself";
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST(CameraModel, PixelToNormalizedAgreesWithOpenCvIterativeUndistortion) {
  const CameraModel camera = EurocLikeCamera();
  std::vector<cv::Point2d> pixels;
  for (double u = 10; u < camera.width_px; u += 37) {
    for (double v = 10; v < camera.height_px; v += 29) pixels.emplace_back(u, v);
  }
  std::vector<cv::Point2d> expected;
  cv::undistortPoints(pixels, expected, camera.K(), camera.D(), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-15));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d xy = camera.PixelToNormalized({pixels[i].x, pixels[i].y});
    EXPECT_NEAR(xy.x(), expected[i].x, 1e-9) << "x of pixel " << pixels[i];
    EXPECT_NEAR(xy.y(), expected[i].y, 1e-9) << "y of pixel " << pixels[i];
  }
}

TEST(TriangulateNormalized, RecoversProjectedPointsOfRandomRigs) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> lateral(-2.0, 2.0);
  std::uniform_real_distribution<double> depth(0.3, 20.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Isometry3d X_C0C1 = RandomRigPose(rng);
    const Eigen::Vector3d p_C0(lateral(rng), lateral(rng), depth(rng));
    const Eigen::Vector3d p_C1 = X_C0C1.inverse() * p_C0;
    if (p_C1.z() <= 0.1) continue;
    const auto p = TriangulateNormalized(X_C0C1, p_C0.head<2>() / p_C0.z(),
                                         p_C1.head<2>() / p_C1.z());
    ASSERT_TRUE(p.has_value()) << "point " << p_C0.transpose() << " must triangulate";
    EXPECT_LT((*p - p_C0).norm(), 1e-9 * p_C0.norm())
        << "triangulate(project(p)) must equal p = " << p_C0.transpose();
  }
}

TEST(TriangulateNormalized, RecoversPointsThroughDistortedPixels) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> lateral(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.5, 8.0);
  StereoRig rig;
  rig.cam0 = rig.cam1 = EurocLikeCamera();
  int checked = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Isometry3d X_C0C1 = RandomRigPose(rng);
    const Eigen::Vector3d p_C0(lateral(rng), lateral(rng) * 0.6, depth(rng));
    const auto uv0 = rig.cam0.Project(p_C0);
    const auto uv1 = rig.cam1.Project(X_C0C1.inverse() * p_C0);
    if (!uv0 || !uv1 || !rig.cam0.InImage(*uv0) || !rig.cam1.InImage(*uv1)) continue;
    const auto p = TriangulateNormalized(X_C0C1, rig.cam0.PixelToNormalized(*uv0),
                                         rig.cam1.PixelToNormalized(*uv1));
    ASSERT_TRUE(p.has_value());
    EXPECT_LT((*p - p_C0).norm(), 1e-7 * p_C0.norm())
        << "distort, undistort and triangulate must give back p = " << p_C0.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 200) << "most random points must be seen by both cameras";
}

TEST(TriangulateNormalized, ParallelRaysHaveNoIntersection) {
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.translation() = Eigen::Vector3d(0.1, 0, 0);
  const Eigen::Vector2d xy(0.2, -0.1);
  EXPECT_FALSE(TriangulateNormalized(X_C0C1, xy, xy).has_value())
      << "identical rays of a translated rig meet at infinity";
}

TEST(TriangulateNormalized, PointsBehindTheCamerasAreRejected) {
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.translation() = Eigen::Vector3d(0.1, 0, 0);
  const Eigen::Vector3d p_C0(0.3, 0.1, -2.0);  // rays through it, cast forwards, diverge
  const Eigen::Vector3d p_C1 = X_C0C1.inverse() * p_C0;
  EXPECT_FALSE(TriangulateNormalized(X_C0C1, p_C0.head<2>() / p_C0.z(), p_C1.head<2>() / p_C1.z())
                   .has_value());
}

TEST(StereoRig, BaselineIsTheDistanceBetweenTheOpticalCentres) {
  StereoRig rig;
  rig.X_BC0.translation() = Eigen::Vector3d(0.1, 0.2, 1.5);
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.translation() = Eigen::Vector3d(0.12, 0.003, -0.004);
  rig.X_BC1 = rig.X_BC0 * X_C0C1;
  EXPECT_NEAR(rig.BaselineM(), X_C0C1.translation().norm(), 1e-15);
  EXPECT_TRUE(rig.X_C0C1().isApprox(X_C0C1, 1e-14));
}

}  // namespace
}  // namespace pointguard::calibration
