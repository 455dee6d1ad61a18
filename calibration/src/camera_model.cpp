#include "pointguard/calibration/camera_model.h"

#include <cmath>

#include <Eigen/Dense>

namespace pointguard::calibration {

namespace {

// Radial-tangential distortion of a normalised point, with its 2x2 Jacobian when asked
// (the Newton step of the inverse needs it).
Eigen::Vector2d Distort(const std::array<double, 4>& d, const Eigen::Vector2d& xy,
                        Eigen::Matrix2d* J = nullptr) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3];
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  const Eigen::Vector2d xy_d(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                             y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (J != nullptr) {
    const double dradial_dr2 = k1 + 2.0 * k2 * r2;  // d radial / d r2; d r2 / dx = 2x
    (*J)(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
    (*J)(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return xy_d;
}

}  // namespace

cv::Matx33d CameraModel::K() const { return {fu, 0, cu, 0, fv, cv, 0, 0, 1}; }

cv::Vec4d CameraModel::D() const {
  return {distortion[0], distortion[1], distortion[2], distortion[3]};
}

Eigen::Vector2d CameraModel::NormalizedToPixel(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d xy_d = Distort(distortion, xy);
  return {fu * xy_d.x() + cu, fv * xy_d.y() + cv};
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p_C) const {
  if (!(p_C.z() > 0)) return std::nullopt;
  return NormalizedToPixel(p_C.head<2>() / p_C.z());
}

Eigen::Vector2d CameraModel::PixelToNormalized(const Eigen::Vector2d& uv_px) const {
  const Eigen::Vector2d xy_d((uv_px.x() - cu) / fu, (uv_px.y() - cv) / fv);
  // Newton on Distort(xy) = xy_d from the distorted point: quadratic convergence, where
  // OpenCV's fixed-point iteration needs tens of steps for strong barrel distortion.
  Eigen::Vector2d xy = xy_d;
  constexpr int kMaxIterations = 20;
  for (int i = 0; i < kMaxIterations; ++i) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d residual = Distort(distortion, xy, &J) - xy_d;
    const Eigen::Vector2d step = J.partialPivLu().solve(residual);
    if (!step.allFinite()) break;
    xy -= step;
    if (step.norm() < 1e-15 * (1.0 + xy.norm())) break;
  }
  return xy;
}

std::optional<Eigen::Vector3d> TriangulateNormalized(const Eigen::Isometry3d& X_C0C1,
                                                     const Eigen::Vector2d& xy0,
                                                     const Eigen::Vector2d& xy1) {
  // Parallax check on the ray directions in C0: DLT of (nearly) parallel rays is a point
  // at infinity whose finite coordinates are noise.
  const Eigen::Vector3d ray0_C0 = xy0.homogeneous().normalized();
  const Eigen::Vector3d ray1_C0 = X_C0C1.linear() * xy1.homogeneous().normalized();
  constexpr double kMinParallaxSin = 1e-9;
  if (ray0_C0.cross(ray1_C0).norm() < kMinParallaxSin) return std::nullopt;

  // Rows x * P.row(2) - P.row(0) and y * P.row(2) - P.row(1) for P0 = [I | 0], P1 = X_C1C0.
  const Eigen::Matrix<double, 3, 4> P0 = Eigen::Matrix<double, 3, 4>::Identity();
  const Eigen::Matrix<double, 3, 4> P1 = X_C0C1.inverse().matrix().topRows<3>();
  Eigen::Matrix4d A;
  A.row(0) = xy0.x() * P0.row(2) - P0.row(0);
  A.row(1) = xy0.y() * P0.row(2) - P0.row(1);
  A.row(2) = xy1.x() * P1.row(2) - P1.row(0);
  A.row(3) = xy1.y() * P1.row(2) - P1.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X.w()) < 1e-12 * X.head<3>().norm()) return std::nullopt;
  const Eigen::Vector3d p_C0 = X.head<3>() / X.w();
  const Eigen::Vector3d p_C1 = X_C0C1.inverse() * p_C0;
  if (!(p_C0.z() > 0) || !(p_C1.z() > 0)) return std::nullopt;
  return p_C0;
}

}  // namespace pointguard::calibration
