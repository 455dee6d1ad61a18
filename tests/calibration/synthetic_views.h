#pragma once
// Synthetic camera images of a calibration board: each pixel of a supersampled image is
// back-projected through the camera's distortion onto the board plane and samples the
// board's printable image; averaging the supersamples anti-aliases the edges.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/calibration/board.h"
#include "pointguard/calibration/camera_model.h"

namespace pointguard::calibration::testing {

class SyntheticBoardCamera {
 public:
  // texture_px_per_unit: resolution of the board image that is sampled (finer than a
  // supersample's footprint on the board, so the texture itself does not alias).
  SyntheticBoardCamera(const CalibrationBoard& board, const CameraModel& camera,
                       double texture_px_per_unit, int supersample = 3)
      : board_(board), camera_(camera), texture_ppu_(texture_px_per_unit),
        supersample_(supersample), texture_(board.Render(texture_px_per_unit)) {
    const int w = camera.width_px * supersample, h = camera.height_px * supersample;
    rays_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        // Supersample (u, v) covers camera pixel ((u + 0.5) / s - 0.5, ...).
        const Eigen::Vector2d uv_px((u + 0.5) / supersample - 0.5, (v + 0.5) / supersample - 0.5);
        rays_[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
            camera.PixelToNormalized(uv_px).homogeneous();
      }
    }
  }

  // The image (CV_8UC1) of the board at pose X_CM (M: the board frame) over a grey
  // background, with Gaussian noise of sigma noise_grey grey levels.
  cv::Mat Render(const Eigen::Isometry3d& X_CM, double noise_grey, cv::RNG& rng) const {
    const int w = camera_.width_px * supersample_, h = camera_.height_px * supersample_;
    // A ray s * (x, y, 1) meets the board plane z_M = 0 where (x, y, 1) ~ H * (x_M, y_M, 1).
    Eigen::Matrix3d H;
    H.col(0) = X_CM.linear().col(0);
    H.col(1) = X_CM.linear().col(1);
    H.col(2) = X_CM.translation();
    const Eigen::Matrix3d H_inv = H.inverse();
    const cv::Point2d origin = board_.RenderedPixel(cv::Point3f(0, 0, 0), texture_ppu_);
    cv::Mat map_x(h, w, CV_32FC1), map_y(h, w, CV_32FC1);
    for (int v = 0; v < h; ++v) {
      auto* mx = map_x.ptr<float>(v);
      auto* my = map_y.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const Eigen::Vector3d m = H_inv * rays_[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                                                static_cast<std::size_t>(u)];
        // m.z() > 0 for rays that hit the plane in front of the camera.
        if (m.z() <= 0) {
          mx[u] = my[u] = -1e6f;
          continue;
        }
        mx[u] = static_cast<float>(origin.x + m.x() / m.z() * texture_ppu_);
        my[u] = static_cast<float>(origin.y + m.y() / m.z() * texture_ppu_);
      }
    }
    cv::Mat fine;
    cv::remap(texture_, fine, map_x, map_y, cv::INTER_LINEAR,
              cv::BORDER_CONSTANT, cv::Scalar(110));
    cv::Mat image;
    cv::resize(fine, image, cv::Size(camera_.width_px, camera_.height_px), 0, 0, cv::INTER_AREA);
    cv::Mat noise(image.size(), CV_32FC1);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_grey);
    cv::Mat noisy;
    image.convertTo(noisy, CV_32FC1);
    noisy += noise;
    noisy.convertTo(image, CV_8UC1);  // saturating
    return image;
  }

  // Whether every board point lands at least margin_px inside the image.
  bool SeesWholeBoard(const Eigen::Isometry3d& X_CM, double margin_px) const {
    for (const cv::Point3f& p : board_.points()) {
      const auto uv = camera_.Project(X_CM * Eigen::Vector3d(p.x, p.y, p.z));
      if (!uv || uv->x() < margin_px || uv->y() < margin_px ||
          uv->x() > camera_.width_px - 1 - margin_px || uv->y() > camera_.height_px - 1 - margin_px) {
        return false;
      }
    }
    return true;
  }

 private:
  const CalibrationBoard& board_;
  CameraModel camera_;
  double texture_ppu_;
  int supersample_;
  cv::Mat texture_;
  std::vector<Eigen::Vector3d> rays_;  // normalised ray of every supersample
};

}  // namespace pointguard::calibration::testing
