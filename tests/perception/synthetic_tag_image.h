#pragma once
// Test images of one AprilTag seen by a calibrated camera, rendered by supersampling the
// tag plane through the exact camera model: the true corner pixels are then known exactly.
// (Unit tests of the refinement use it; the acceptance tests use `pointguard generate`.)
#include <random>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/calibration/apriltag_family.h"
#include "pointguard/calibration/camera_model.h"
#include "pointguard/perception/tag_pose.h"

namespace pointguard::perception::testing {

// The refinement tests' camera: 640x480, f = 460 px, radial k1 and k2 and a little tangential.
inline calibration::CameraModel TestCamera(double k1, double k2) {
  calibration::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fu = camera.fv = 460;
  camera.cu = 319.5;
  camera.cv = 239.5;
  camera.distortion = {k1, k2, 0.0002, -0.0001};
  return camera;
}

// X_CT from a position and Z-Y-X angles [rad].
inline Eigen::Isometry3d TagPose(double x, double y, double z, double ax, double ay, double az) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  X.linear() = (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
                   .matrix();
  return X;
}

struct TagImageSettings {
  int supersampling = 6;      // samples per pixel along each axis
  double blur_sigma_px = 0;   // Gaussian blur after integration [px]
  double noise_sigma = 0;     // additive Gaussian noise [grey levels]
  double black = 30, white = 230, background = 170;
  unsigned seed = 1;
};

inline cv::Mat RenderTag(const calibration::CameraModel& camera, const Eigen::Isometry3d& X_CT,
                         const calibration::TagFamily& family, int id, double tag_size_m,
                         const TagImageSettings& settings = {}) {
  const cv::Mat bitmap = family.Bitmap(id);
  const int total = family.total_width();
  const double cell_m = tag_size_m / family.width_at_border();
  cv::Mat image(camera.height_px, camera.width_px, CV_64FC1, cv::Scalar(settings.background));
  // Bounding box of the whole bitmap's projection.
  const double half = total * cell_m / 2;
  double u0 = camera.width_px, u1 = 0, v0 = camera.height_px, v1 = 0;
  for (const auto& p : {Eigen::Vector3d(-half, -half, 0), Eigen::Vector3d(half, -half, 0),
                        Eigen::Vector3d(half, half, 0), Eigen::Vector3d(-half, half, 0)}) {
    const auto uv = camera.Project(X_CT * p);
    if (!uv) return cv::Mat();
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  const Eigen::Isometry3d X_TC = X_CT.inverse();
  const int n = settings.supersampling;
  for (int v = std::max(0, int(v0) - 3); v <= std::min(camera.height_px - 1, int(v1) + 3); ++v) {
    for (int u = std::max(0, int(u0) - 3); u <= std::min(camera.width_px - 1, int(u1) + 3); ++u) {
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const Eigen::Vector2d uv(u - 0.5 + (j + 0.5) / n, v - 0.5 + (i + 0.5) / n);
          const Eigen::Vector3d ray_C = camera.PixelToNormalized(uv).homogeneous();
          const Eigen::Vector3d o_T = X_TC.translation(), d_T = X_TC.linear() * ray_C;
          double value = settings.background;
          if (std::abs(d_T.z()) > 1e-12) {
            const double lambda = -o_T.z() / d_T.z();
            const Eigen::Vector3d p_T = o_T + lambda * d_T;
            const double col = p_T.x() / cell_m + total / 2.0, row = p_T.y() / cell_m + total / 2.0;
            if (lambda > 0 && col >= 0 && row >= 0 && col < total && row < total) {
              const bool white = bitmap.at<uint8_t>(int(row), int(col)) > 127;
              value = white ? settings.white : settings.black;
            }
          }
          sum += value;
        }
      }
      image.at<double>(v, u) = sum / (n * n);
    }
  }
  if (settings.blur_sigma_px > 0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), settings.blur_sigma_px);
  }
  if (settings.noise_sigma > 0) {
    std::mt19937 rng(settings.seed);
    std::normal_distribution<double> noise(0, settings.noise_sigma);
    for (int v = 0; v < image.rows; ++v) {
      for (int u = 0; u < image.cols; ++u) image.at<double>(v, u) += noise(rng);
    }
  }
  cv::Mat grey;
  image.convertTo(grey, CV_8UC1);  // rounds and saturates
  return grey;
}

// The true corner pixels of the black border, in libapriltag's order.
inline Corners2d TrueCorners(const calibration::CameraModel& camera, const Eigen::Isometry3d& X_CT,
                             double tag_size_m) {
  Corners2d corners;
  const auto p_T = TagCornersInTag(tag_size_m);
  for (int k = 0; k < 4; ++k) corners[k] = *camera.Project(X_CT * p_T[k]);
  return corners;
}

}  // namespace pointguard::perception::testing
