#include "pointguard/calibration/stereo_rectification.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace pointguard::calibration {

namespace {

cv::Matx33d ToCv(const Eigen::Matrix3d& m) {
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = m(r, c);
  }
  return out;
}

}  // namespace

StereoRectification RectifyStereo(const StereoRig& rig, double alpha) {
  if (rig.cam0.width_px <= 0 || rig.cam0.height_px <= 0) {
    throw std::invalid_argument("rectification: cam0 resolution " + std::to_string(rig.cam0.width_px) +
                                "x" + std::to_string(rig.cam0.height_px) + " is empty");
  }
  // OpenCV wants the transform taking C0 coordinates to C1 coordinates.
  const Eigen::Isometry3d X_C1C0 = rig.X_C0C1().inverse();
  const cv::Matx33d R_C1C0 = ToCv(X_C1C0.linear());
  const cv::Vec3d p_C1C0(X_C1C0.translation().x(), X_C1C0.translation().y(),
                         X_C1C0.translation().z());
  StereoRectification out;
  out.image_size = cv::Size(rig.cam0.width_px, rig.cam0.height_px);
  cv::Mat R0, R1, P0, P1, Q;
  cv::stereoRectify(rig.cam0.K(), rig.cam0.D(), rig.cam1.K(), rig.cam1.D(), out.image_size,
                    R_C1C0, p_C1C0, R0, R1, P0, P1, Q, cv::CALIB_ZERO_DISPARITY, alpha,
                    out.image_size);
  out.R0 = cv::Matx33d(R0);
  out.R1 = cv::Matx33d(R1);
  out.P0 = cv::Matx34d(P0);
  out.P1 = cv::Matx34d(P1);
  out.Q = cv::Matx44d(Q);
  return out;
}

Eigen::Vector2d RectifyPixel(const CameraModel& camera, const cv::Matx33d& R, const cv::Matx34d& P,
                             const Eigen::Vector2d& uv_px) {
  const Eigen::Vector2d xy = camera.PixelToNormalized(uv_px);
  const cv::Vec3d ray = R * cv::Vec3d(xy.x(), xy.y(), 1.0);
  return {P(0, 0) * ray[0] / ray[2] + P(0, 2), P(1, 1) * ray[1] / ray[2] + P(1, 2)};
}

double RectifiedEpipolarErrorPx(const StereoRig& rig, const StereoRectification& rectification,
                                const std::vector<Eigen::Vector2d>& uv0_px,
                                const std::vector<Eigen::Vector2d>& uv1_px) {
  if (uv0_px.size() != uv1_px.size()) {
    throw std::invalid_argument("rectified epipolar error: " + std::to_string(uv0_px.size()) +
                                " left points but " + std::to_string(uv1_px.size()) + " right");
  }
  if (uv0_px.empty()) return 0.0;
  double sum = 0;
  for (std::size_t i = 0; i < uv0_px.size(); ++i) {
    const Eigen::Vector2d r0 = RectifyPixel(rig.cam0, rectification.R0, rectification.P0, uv0_px[i]);
    const Eigen::Vector2d r1 = RectifyPixel(rig.cam1, rectification.R1, rectification.P1, uv1_px[i]);
    sum += std::abs(r0.y() - r1.y());
  }
  return sum / static_cast<double>(uv0_px.size());
}

StereoRectifier::StereoRectifier(const StereoRig& rig, const StereoRectification& rectification) {
  cv::initUndistortRectifyMap(rig.cam0.K(), rig.cam0.D(), rectification.R0, rectification.P0,
                              rectification.image_size, CV_32FC1, map0x_, map0y_);
  cv::initUndistortRectifyMap(rig.cam1.K(), rig.cam1.D(), rectification.R1, rectification.P1,
                              rectification.image_size, CV_32FC1, map1x_, map1y_);
}

void StereoRectifier::Rectify(const cv::Mat& raw0, const cv::Mat& raw1, cv::Mat& rectified0,
                              cv::Mat& rectified1) const {
  cv::remap(raw0, rectified0, map0x_, map0y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(raw1, rectified1, map1x_, map1y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

}  // namespace pointguard::calibration
