#include "pointguard/perception/tag_pose.h"

#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "skew.h"

namespace pointguard::perception {

using internal::Hat;

std::array<Eigen::Vector3d, 4> TagCornersInTag(double tag_size_m) {
  const double h = tag_size_m / 2;
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0),
          Eigen::Vector3d(-h, -h, 0)};
}

std::optional<Eigen::Isometry3d> EstimateTagPoseMono(const calibration::CameraModel& camera,
                                                     const Corners2d& corners_px,
                                                     double tag_size_m) {
  // OpenCV's IPPE_SQUARE expects exactly libapriltag's corner order and tag frame.
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : TagCornersInTag(tag_size_m)) object.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> image;
  for (const Eigen::Vector2d& c : corners_px) image.emplace_back(c.x(), c.y());
  cv::Mat rvec, tvec;
  const cv::Mat K(camera.K()), D(camera.D());
  if (!cv::solvePnP(object, image, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) {
    return std::nullopt;
  }
  cv::solvePnPRefineLM(object, image, K, D, rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d X_CT = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X_CT.linear()(r, c) = R.at<double>(r, c);
    X_CT.translation()(r) = tvec.at<double>(r);
  }
  if (!(X_CT.translation().z() > 0)) return std::nullopt;
  return X_CT;
}

namespace {

// exp of a twist [w; v] on SE(3), applied on the left.
Eigen::Isometry3d ExpSE3(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d w = xi.head<3>(), v = xi.tail<3>();
  const double theta = w.norm();
  const Eigen::Matrix3d W = Hat(w);
  Eigen::Matrix3d R, V;
  if (theta < 1e-9) {
    R = Eigen::Matrix3d::Identity() + W;
    V = Eigen::Matrix3d::Identity() + 0.5 * W;
  } else {
    const double a = std::sin(theta) / theta;
    const double b = (1 - std::cos(theta)) / (theta * theta);
    const double c = (1 - a) / (theta * theta);
    R = Eigen::Matrix3d::Identity() + a * W + b * W * W;
    V = Eigen::Matrix3d::Identity() + b * W + c * W * W;
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = V * v;
  return X;
}

struct NormalEquations {
  Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
  double cost = 0;  // sum of squared errors [px^2]
  bool valid = true;
};

// Normal equations of the 16 pixel-scaled residuals at X_C0T, for a left perturbation
// of X_C0T expressed in C0.
NormalEquations Linearize(const Eigen::Isometry3d& X_C0T, const Eigen::Isometry3d& X_C1C0,
                          const std::array<Eigen::Vector3d, 4>& p_T, const Corners2d& xy0,
                          const Corners2d& xy1, double f0, double f1) {
  NormalEquations n;
  for (int cam = 0; cam < 2; ++cam) {
    const Corners2d& xy = cam == 0 ? xy0 : xy1;
    const double f = cam == 0 ? f0 : f1;
    const Eigen::Matrix3d R_CC0 =
        cam == 0 ? Eigen::Matrix3d::Identity().eval() : Eigen::Matrix3d(X_C1C0.linear());
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_C0 = X_C0T * p_T[k];
      const Eigen::Vector3d p_C = cam == 0 ? p_C0 : X_C1C0 * p_C0;
      if (!(p_C.z() > 1e-6)) {
        n.valid = false;
        return n;
      }
      const double iz = 1.0 / p_C.z();
      const Eigen::Vector2d r = f * (p_C.head<2>() * iz - xy[k]);
      Eigen::Matrix<double, 2, 3> dproj;
      dproj << iz, 0, -p_C.x() * iz * iz, 0, iz, -p_C.y() * iz * iz;
      Eigen::Matrix<double, 3, 6> dp_C0;
      dp_C0 << -Hat(p_C0), Eigen::Matrix3d::Identity();
      const Eigen::Matrix<double, 2, 6> J = f * dproj * R_CC0 * dp_C0;
      n.JtJ += J.transpose() * J;
      n.Jtr += J.transpose() * r;
      n.cost += r.squaredNorm();
    }
  }
  return n;
}

}  // namespace

std::optional<StereoTagFit> FitTagPoseStereo(const Eigen::Isometry3d& X_C0C1,
                                             const Corners2d& xy0, const Corners2d& xy1,
                                             double f0_px, double f1_px, double tag_size_m,
                                             const StereoTagFitSettings& settings) {
  const std::array<Eigen::Vector3d, 4> p_T = TagCornersInTag(tag_size_m);
  // Start: the rigid motion that best maps the model corners onto the triangulated ones.
  Eigen::Matrix<double, 3, 4> model, measured;
  for (int k = 0; k < 4; ++k) {
    const std::optional<Eigen::Vector3d> p_C0 =
        calibration::TriangulateNormalized(X_C0C1, xy0[k], xy1[k]);
    if (!p_C0) return std::nullopt;
    model.col(k) = p_T[k];
    measured.col(k) = *p_C0;
  }
  const Eigen::Matrix4d start = Eigen::umeyama(model, measured, /*with_scaling=*/false);
  Eigen::Isometry3d X_C0T(start);
  if (!X_C0T.matrix().allFinite()) return std::nullopt;

  const Eigen::Isometry3d X_C1C0 = X_C0C1.inverse();
  NormalEquations n = Linearize(X_C0T, X_C1C0, p_T, xy0, xy1, f0_px, f1_px);
  if (!n.valid) return std::nullopt;
  double lambda = 1e-6;
  StereoTagFit fit;
  for (fit.iterations = 0; fit.iterations < settings.max_iterations; ++fit.iterations) {
    Eigen::Matrix<double, 6, 6> A = n.JtJ;
    A.diagonal() *= 1.0 + lambda;
    const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(n.Jtr);
    if (!step.allFinite()) return std::nullopt;
    const Eigen::Isometry3d candidate = ExpSE3(step) * X_C0T;
    const NormalEquations next = Linearize(candidate, X_C1C0, p_T, xy0, xy1, f0_px, f1_px);
    if (next.valid && next.cost <= n.cost) {
      X_C0T = candidate;
      const bool converged = n.cost - next.cost < 1e-12 * (1.0 + n.cost) || step.norm() < 1e-12;
      n = next;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (converged) break;
    } else {
      lambda *= 10;
      if (lambda > 1e6) break;
    }
  }
  fit.X_C0T = X_C0T;
  fit.rms_px = std::sqrt(n.cost / 8.0);
  // 16 residuals, 6 parameters: the residual estimates the corner noise (never below the floor).
  const double sigma_px = std::max(settings.sigma_floor_px, std::sqrt(n.cost / 10.0));
  const Eigen::Matrix<double, 6, 6> cov_xi =
      sigma_px * sigma_px * n.JtJ.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  // A left perturbation moves the centre t by -[t]x w + v.
  Eigen::Matrix<double, 3, 6> A;
  A << -Hat(X_C0T.translation()), Eigen::Matrix3d::Identity();
  fit.covariance_p_C0T = A * cov_xi * A.transpose();
  if (!fit.X_C0T.matrix().allFinite() || !fit.covariance_p_C0T.allFinite()) return std::nullopt;
  return fit;
}

}  // namespace pointguard::perception
