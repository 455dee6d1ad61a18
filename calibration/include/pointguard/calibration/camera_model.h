#pragma once
// Pinhole cameras with radial-tangential ("plumb bob") distortion, and stereo rigs.
// The model is OpenCV's with k3 = 0, and EuRoC's `radial-tangential` with [k1, k2, p1, p2].
// Frames: C0/C1 are the left/right optical frames (x right, y down, z forward), B the robot
// base (or C0 itself when no robot frame is known).
#include <array>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace pointguard::calibration {

struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fu = 0, fv = 0;  // focal lengths [px]
  double cu = 0, cv = 0;  // principal point [px]
  std::array<double, 4> distortion{};  // k1, k2, p1, p2 (dimensionless)

  cv::Matx33d K() const;
  cv::Vec4d D() const;

  // Distorts a normalised image point (x/z, y/z) and maps it to pixels.
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& xy) const;
  // Pixel of a point in this camera's optical frame; nullopt when z <= 0 (behind the camera).
  // Pixels outside the image are returned as they are: callers decide what is in view.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_C) const;
  // Inverse of NormalizedToPixel (iterative undistortion, accurate to 1e-10 in normalised units
  // inside the image).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& uv_px) const;
  bool InImage(const Eigen::Vector2d& uv_px) const {
    return uv_px.x() >= 0 && uv_px.y() >= 0 && uv_px.x() <= width_px && uv_px.y() <= height_px;
  }
};

// A calibrated stereo pair. cam0 is the left camera.
// Invariant: X_BC1 == X_BC0 * X_C0C1 (both are stored so that B-frame users need no algebra).
struct StereoRig {
  CameraModel cam0, cam1;
  Eigen::Isometry3d X_BC0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_BC1 = Eigen::Isometry3d::Identity();
  double rate_hz = 0;  // nominal frame rate [Hz]

  Eigen::Isometry3d X_C0C1() const { return X_BC0.inverse() * X_BC1; }
  double BaselineM() const { return X_C0C1().translation().norm(); }
  // The midpoint of the two optical centres in B: where the rig's lines of sight start.
  Eigen::Vector3d CentreInB() const { return 0.5 * (X_BC0.translation() + X_BC1.translation()); }
};

// Triangulates one point seen at normalised (undistorted) coordinates in both cameras by
// linear least squares (DLT on the two rays). Result in C0. Returns nullopt when the rays are
// (nearly) parallel or the point lies behind either camera.
std::optional<Eigen::Vector3d> TriangulateNormalized(const Eigen::Isometry3d& X_C0C1,
                                                     const Eigen::Vector2d& xy0,
                                                     const Eigen::Vector2d& xy1);

}  // namespace pointguard::calibration
