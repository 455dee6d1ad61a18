// The stereo renderer's geometry and ground truth: corner order and projection, depth order
// between tags and occluders, visibility states and fractions, anti-aliasing, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "pointguard/robot_sim/stereo_renderer.h"

namespace pointguard::robot_sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kF = 500;  // focal length of the test rig [px]

// An ideal pinhole pair with B = C0, so scene coordinates are the left camera's.
calibration::StereoRig PinholeRig() {
  calibration::StereoRig rig;
  for (calibration::CameraModel* camera : {&rig.cam0, &rig.cam1}) {
    camera->width_px = 320;
    camera->height_px = 240;
    camera->fu = camera->fv = kF;
    camera->cu = 159.5;
    camera->cv = 119.5;
  }
  rig.X_BC1.translation() = Vector3d(0.065, 0, 0);
  return rig;
}

Eigen::Isometry3d At(const Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

StereoRenderer MakeRenderer(RenderSettings settings = {}) {
  return StereoRenderer(PinholeRig(), settings, Background{});
}

TEST(StereoRenderer, CornersAreProjectionsInAprilTagOrder) {
  StereoRenderer renderer = MakeRenderer();
  Scene scene;
  scene.targets.push_back({3, At({0.02, -0.01, 0.6})});
  const StereoView view = renderer.Render(scene, 0);
  const TargetView& left = view.left.targets[0];
  ASSERT_EQ(left.visibility, datasets::Visibility::kVisible);
  EXPECT_EQ(left.visible_fraction, 1.0);
  const std::array<Vector3d, 4> corners = TagCorners(0.08);
  for (std::size_t k = 0; k < 4; ++k) {
    const Vector2d expected = *renderer.rig().cam0.Project(scene.targets[0].X_BT * corners[k]);
    EXPECT_LT((left.corners_px[k] - expected).norm(), 1e-12) << "corner " << k;
  }
  // Tag x along image right, y along image down: (-1,+1) is bottom-left, then
  // bottom-right, top-right, top-left: counter-clockwise as seen in the image.
  EXPECT_LT(left.corners_px[0].x(), left.corners_px[1].x());
  EXPECT_GT(left.corners_px[0].y(), left.corners_px[3].y());
  EXPECT_GT(left.corners_px[2].x(), left.corners_px[3].x());
  double twice_area = 0;  // shoelace in image coordinates (y down): negative = counter-clockwise
  for (std::size_t k = 0; k < 4; ++k) {
    const Vector2d& a = left.corners_px[k];
    const Vector2d& b = left.corners_px[(k + 1) % 4];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_LT(twice_area, 0) << "corners should wind counter-clockwise on screen";
  // The right camera sits 6.5 cm to the right: the tag shifts left by f b / z.
  EXPECT_NEAR(left.corners_px[0].x() - view.right.targets[0].corners_px[0].x(),
              kF * 0.065 / 0.6, 1e-9);
}

TEST(StereoRenderer, TagEdgesAreAreaAntiAliased) {
  RenderSettings settings;
  settings.supersampling = 16;
  StereoRenderer renderer = MakeRenderer(settings);
  Scene scene;
  const double depth = 0.5, x = 0.00123;  // puts the edge at a fractional pixel position
  scene.targets.push_back({0, At({x, 0, depth})});
  const cv::Mat image = renderer.Render(scene, 0).left.image;
  // The black border's left edge, at the row through the tag centre.
  const double u_edge = 159.5 + kF * (x - 0.04) / depth;
  const int u = static_cast<int>(std::lround(u_edge));
  const int v = 120;
  const double black_fraction = u + 0.5 - u_edge;
  ASSERT_GT(black_fraction, 0.1);
  ASSERT_LT(black_fraction, 0.9);
  const double white = image.at<std::uint8_t>(v, u - 3), black = image.at<std::uint8_t>(v, u + 3);
  ASSERT_GT(white - black, 150) << "quiet zone white, border black";
  const double expected = white + black_fraction * (black - white);
  EXPECT_NEAR(image.at<std::uint8_t>(v, u), expected, (white - black) / 32 + 1)
      << "edge pixel should hold the area-weighted mean of black and white";
}

TEST(StereoRenderer, OccluderInFrontHidesTheTagAndOneBehindDoesNot) {
  StereoRenderer renderer = MakeRenderer();
  Scene scene;
  scene.targets.push_back({1, At({0, 0, 1.0})});
  const cv::Mat clear = renderer.Render(scene, 0).left.image.clone();
  // A sphere on the line of sight at half the distance: a disc of radius ~10 px over a
  // 40 px square: 1 - pi 10^2 / 40^2 of the square stays visible.
  const double radius = 0.01;
  scene.occluders.push_back({Vector3d(0, 0, 0.5), Vector3d(0, 0, 0.5), radius, 0.8});
  const StereoView hidden = renderer.Render(scene, 0);
  EXPECT_EQ(hidden.left.targets[0].visibility, datasets::Visibility::kOccluded);
  const double r_px = kF * radius / std::sqrt(0.25 - radius * radius);
  const double square_px = kF * 0.08;
  EXPECT_NEAR(hidden.left.targets[0].visible_fraction,
              1 - std::numbers::pi * r_px * r_px / (square_px * square_px), 0.01);
  EXPECT_NE(hidden.left.image.at<std::uint8_t>(120, 160), clear.at<std::uint8_t>(120, 160))
      << "the sphere should be drawn over the tag centre";
  // Behind the tag it is hidden by the card: the image and the truth are the clear ones.
  scene.occluders[0].p_BA = scene.occluders[0].p_BB = Vector3d(0, 0, 1.5);
  const StereoView behind = renderer.Render(scene, 0);
  EXPECT_EQ(behind.left.targets[0].visibility, datasets::Visibility::kVisible);
  EXPECT_EQ(behind.left.targets[0].visible_fraction, 1.0);
  EXPECT_EQ(cv::norm(behind.left.image, clear, cv::NORM_INF), 0);
}

TEST(StereoRenderer, NearerTagOccludesFartherTag) {
  StereoRenderer renderer = MakeRenderer();
  Scene scene;
  scene.targets.push_back({1, At({0, 0, 1.2})});
  scene.targets.push_back({2, At({0.01, 0, 0.7})});
  const StereoView view = renderer.Render(scene, 0);
  EXPECT_EQ(view.left.targets[0].visibility, datasets::Visibility::kOccluded);
  EXPECT_LT(view.left.targets[0].visible_fraction, 0.05);
  EXPECT_EQ(view.left.targets[1].visibility, datasets::Visibility::kVisible);
}

TEST(StereoRenderer, CapsuleCrossingTheCameraPlaneIsDrawn) {
  StereoRenderer renderer = MakeRenderer();
  Scene scene;
  const cv::Mat empty = renderer.Render(scene, 0).left.image.clone();
  // An arm passing beside the camera, one end behind it: clipped at the near plane.
  scene.occluders.push_back({Vector3d(0.1, 0.02, -0.3), Vector3d(0.1, 0.02, 0.6), 0.03, 0.8});
  const cv::Mat with_arm = renderer.Render(scene, 0).left.image;
  const Vector2d far_end = *renderer.rig().cam0.Project({0.1, 0.02, 0.6});
  EXPECT_NE(with_arm.at<std::uint8_t>(static_cast<int>(far_end.y()), static_cast<int>(far_end.x()) + 20),
            empty.at<std::uint8_t>(static_cast<int>(far_end.y()), static_cast<int>(far_end.x()) + 20));
  cv::Mat differs;
  cv::compare(with_arm, empty, differs, cv::CMP_NE);
  EXPECT_GT(cv::countNonZero(differs(cv::Rect(240, 0, 80, 240))), 3000)
      << "the near part of the capsule should cover much of the image's right edge";
}

TEST(StereoRenderer, TargetsBehindOutsideOrFacingAwayAreOutOfView) {
  StereoRenderer renderer = MakeRenderer();
  Scene scene;
  scene.targets.push_back({0, At({0, 0, -0.5})});                     // behind the camera
  scene.targets.push_back({1, At({0.5, 0, 0.6})});                    // beside the image
  scene.targets.push_back({2, At({0, 0, 0.6}, Eigen::AngleAxisd(std::numbers::pi, Vector3d::UnitY())
                                                   .toRotationMatrix())});  // back to the camera
  const StereoView view = renderer.Render(scene, 0);
  for (const TargetView& target : view.left.targets) {
    EXPECT_EQ(target.visibility, datasets::Visibility::kOutOfView) << "tag " << target.id;
    EXPECT_EQ(target.visible_fraction, 0);
  }
  EXPECT_TRUE(std::isnan(view.left.targets[0].corners_px[0].x())) << "no pixel behind the camera";
  const int back = view.left.image.at<std::uint8_t>(120, 160);
  EXPECT_GT(back, 100) << "the card's plain back is drawn";
  EXPECT_LT(back, 200);
}

TEST(StereoRenderer, SameSeedSameImagesAndNoiseHasTheRequestedSigma) {
  RenderSettings noisy;
  noisy.noise_sigma = 4.0;
  StereoRenderer renderer = MakeRenderer(noisy);
  Scene scene;
  scene.targets.push_back({5, At({0.0, 0.0, 0.8})});
  const StereoView a = renderer.Render(scene, 11);
  const StereoView b = renderer.Render(scene, 11);
  const StereoView c = renderer.Render(scene, 12);
  EXPECT_EQ(cv::norm(a.left.image, b.left.image, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.right.image, b.right.image, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a.left.image, c.left.image, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a.left.image, a.right.image, cv::NORM_INF), 0) << "independent noise per camera";
  // Two independent noisy images of the same scene differ by noise of sigma * sqrt(2)
  // (against the clean image, rounding would bias the mean by up to half a grey level).
  cv::Mat difference, other;
  a.left.image.convertTo(difference, CV_32F);
  c.left.image.convertTo(other, CV_32F);
  difference -= other;
  cv::Scalar mean, sigma;
  cv::meanStdDev(difference, mean, sigma);
  EXPECT_NEAR(sigma[0] / std::sqrt(2.0), 4.0, 0.15);
  EXPECT_NEAR(mean[0], 0.0, 0.1);
}

TEST(StereoRenderer, BlurSoftensEdgesAndGainScalesBrightness) {
  Scene scene;
  scene.targets.push_back({4, At({0.0, 0.0, 0.5})});
  const auto sharpest_step = [](const cv::Mat& image) {
    cv::Mat dx;
    cv::Sobel(image, dx, CV_32F, 1, 0, 1);
    double low, high;
    cv::minMaxLoc(cv::abs(dx), &low, &high);
    return high;
  };
  const cv::Mat sharp = MakeRenderer().Render(scene, 0).left.image;
  RenderSettings blurred;
  blurred.blur_sigma_px = 1.5;
  EXPECT_LT(sharpest_step(MakeRenderer(blurred).Render(scene, 0).left.image), 0.6 * sharpest_step(sharp));
  RenderSettings dim;
  dim.gain = 0.5;
  const cv::Mat dark = MakeRenderer(dim).Render(scene, 0).left.image;
  EXPECT_NEAR(cv::mean(dark)[0], 0.5 * cv::mean(sharp)[0], 0.6) << "grey = gain * radiance";
}

TEST(StereoRenderer, ExposureAveragesMotionAndKeepsTheMiddleTruth) {
  StereoRenderer renderer = MakeRenderer();
  std::vector<Scene> exposure(5);
  for (std::size_t j = 0; j < exposure.size(); ++j) {
    // 2.5 mm per sample at 0.5 m: 2.5 px steps, a 10 px smear in all.
    exposure[j].targets.push_back({4, At({0.0025 * (static_cast<double>(j) - 2), 0.0, 0.5})});
  }
  const Eigen::Isometry3d X_BC0 = renderer.rig().X_BC0;
  const StereoView blurred = renderer.Render(exposure, X_BC0, 0);
  const StereoView middle = renderer.Render(exposure[2], X_BC0, 0);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(blurred.left.targets[0].corners_px[k], middle.left.targets[0].corners_px[k]);
  }
  EXPECT_GT(cv::norm(blurred.left.image, middle.left.image, cv::NORM_INF), 50) << "edges smear";
  const std::vector<Scene> still(3, exposure[2]);
  EXPECT_LE(cv::norm(renderer.Render(still, X_BC0, 0).left.image, middle.left.image, cv::NORM_INF), 1)
      << "an exposure of a still scene is that scene";
  EXPECT_THROW(renderer.Render(std::span<const Scene>(), X_BC0, 0), std::invalid_argument);
}

TEST(StereoRenderer, BackgroundFollowsAMovingHead) {
  const calibration::StereoRig rig = PinholeRig();
  StereoRenderer renderer(rig, {}, MakeBackground(DefaultBackgroundPhoto(), 3));
  Scene scene;
  Eigen::Isometry3d X_BC0 = At({0.1, 0.0, 1.2});
  X_BC0.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // looking along +x of B
  const cv::Mat first = renderer.Render(scene, X_BC0, 0).left.image.clone();
  cv::Scalar mean, sigma;
  cv::meanStdDev(first, mean, sigma);
  EXPECT_GT(sigma[0], 10) << "a textured wall, not a flat grey";
  const Eigen::Isometry3d turned = X_BC0 * Eigen::AngleAxisd(0.2, Vector3d::UnitY());
  const cv::Mat second = renderer.Render(scene, turned, 0).left.image.clone();
  EXPECT_GT(cv::norm(first, second, cv::NORM_L1) / first.total(), 5);
  EXPECT_EQ(cv::norm(renderer.Render(scene, X_BC0, 0).left.image, first, cv::NORM_INF), 0)
      << "returning to the first pose gives the first image";
}

TEST(StereoRenderer, InvalidSettingsAndIdsAreRejected) {
  RenderSettings settings;
  settings.supersampling = 0;
  EXPECT_THROW(MakeRenderer(settings), std::invalid_argument);
  settings = {};
  settings.tag_family = "tag99h99";
  EXPECT_THROW(MakeRenderer(settings), std::invalid_argument);
  StereoRenderer renderer = MakeRenderer();
  Scene scene;
  scene.targets.push_back({587, At({0, 0, 1})});
  EXPECT_THROW(renderer.Render(scene, 0), std::out_of_range) << "tag36h11 has ids 0..586";
}

TEST(StereoRenderer, ProceduralTextureIsDeterministic) {
  const cv::Mat a = ProceduralTexture({64, 48}, 5), b = ProceduralTexture({64, 48}, 5);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, ProceduralTexture({64, 48}, 6), cv::NORM_INF), 0);
  EXPECT_FALSE(MakeBackground("/nonexistent.jpg", 1).wall.empty()) << "falls back to procedural";
}

}  // namespace
}  // namespace pointguard::robot_sim
