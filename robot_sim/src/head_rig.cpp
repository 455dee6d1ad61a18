#include "pointguard/robot_sim/head_rig.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pointguard::robot_sim {

namespace {

// Optical frame (x right, y down, z along the optical axis) in the camera's link frame, whose z
// is up: for the native head (x forward) x_O = -y_L, y_O = -z_L. An axis along the link's z
// takes its y as down.
Eigen::Matrix3d R_LOptical(const Eigen::Vector3d& axis_L = Eigen::Vector3d::UnitX()) {
  const Eigen::Vector3d z = axis_L.normalized();
  const Eigen::Vector3d up = std::abs(z.z()) < 0.99 ? Eigen::Vector3d(Eigen::Vector3d::UnitZ()) : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
  Eigen::Matrix3d R;
  R.col(0) = z.cross(up).normalized();
  R.col(1) = z.cross(R.col(0));
  R.col(2) = z;
  return R;
}

// A camera's intrinsics at 640 x 480, scaled to the requested size (pixel centres at
// integers, so the principal point scales about -1/2).
calibration::CameraModel Scaled(double fu, double fv, double cu, double cv,
                                std::array<double, 4> distortion, int width_px, int height_px) {
  const double s = width_px / 640.0;
  calibration::CameraModel camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.fu = fu * s;
  camera.fv = fv * s;
  camera.cu = (cu + 0.5) * s - 0.5;
  camera.cv = (cv + 0.5) * (height_px / 480.0) - 0.5;
  camera.distortion = distortion;
  return camera;
}

const control::BodyPoint& CameraPoint(const control::RobotModel& model) {
  if (model.camera().point < 0) throw control::ModelError("model '" + model.name() + "' declares no camera");
  return model.points()[static_cast<std::size_t>(model.camera().point)];
}

}  // namespace

Eigen::Isometry3d HeadToLeftCamera(const Eigen::Vector3d& p_LC, const Eigen::Vector3d& axis_L) {
  Eigen::Isometry3d X_LC0 = Eigen::Isometry3d::Identity();
  X_LC0.linear() = R_LOptical(axis_L);
  X_LC0.translation() = p_LC - X_LC0.linear().col(0) * (kHeadBaselineM / 2);
  return X_LC0;
}

Eigen::Isometry3d HeadToRightCamera(const Eigen::Vector3d& p_LC, const Eigen::Vector3d& axis_L) {
  // A real pair is never perfectly parallel: 0.15 deg of toe-in and 0.1 deg of roll.
  Eigen::Isometry3d X_LC1 = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R_LO = R_LOptical(axis_L);
  X_LC1.linear() = R_LO * Eigen::AngleAxisd(-0.0026, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                   Eigen::AngleAxisd(0.0017, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_LC1.translation() = p_LC + R_LO.col(0) * (kHeadBaselineM / 2);
  return X_LC1;
}

calibration::StereoRig HumanoidHeadRig(int width_px, int height_px, double rate_hz,
                                       const Eigen::Isometry3d& X_BL, const Eigen::Vector3d& p_LC,
                                       const Eigen::Vector3d& axis_L) {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    throw std::invalid_argument("head rig: resolution " + std::to_string(width_px) + "x" +
                                std::to_string(height_px) + " is not in 16..8192");
  }
  if (!(rate_hz > 0)) {
    throw std::invalid_argument("head rig: rate " + std::to_string(rate_hz) + " Hz is not positive");
  }
  calibration::StereoRig rig;
  rig.cam0 = Scaled(460.0, 459.2, 321.3, 238.9, {-0.062, 0.013, 0.0004, -0.0003}, width_px, height_px);
  rig.cam1 = Scaled(461.4, 460.5, 318.2, 240.6, {-0.058, 0.011, -0.0002, 0.0005}, width_px, height_px);
  rig.X_BC0 = X_BL * HeadToLeftCamera(p_LC, axis_L);
  rig.X_BC1 = X_BL * HeadToRightCamera(p_LC, axis_L);
  rig.rate_hz = rate_hz;
  return rig;
}

calibration::StereoRig HumanoidHeadRig(int width_px, int height_px, double rate_hz,
                                       const control::RobotModel& model,
                                       const control::KinematicsWorkspace& ws) {
  const control::BodyPoint& camera = CameraPoint(model);
  return HumanoidHeadRig(width_px, height_px, rate_hz, ws.X_BL(camera.link), camera.p_LP, model.camera().optical_axis_L);
}

Eigen::Isometry3d HeadCameraPose(const control::RobotModel& model,
                                 const control::KinematicsWorkspace& ws) {
  const control::BodyPoint& camera = CameraPoint(model);
  return ws.X_BL(camera.link) * HeadToLeftCamera(camera.p_LP, model.camera().optical_axis_L);
}

std::vector<Occluder> RobotOccluders(const control::RobotModel& model,
                                     const control::KinematicsWorkspace& ws,
                                     const std::vector<std::string>& exclude) {
  constexpr double kCoverAlbedo = 0.85;  // ASIMO's white shell
  constexpr double kHandAlbedo = 0.35;   // its dark grey hands
  std::vector<Occluder> occluders;
  for (const control::Segment& segment : model.segments()) {
    if (std::find(exclude.begin(), exclude.end(), segment.name) != exclude.end()) continue;
    const Eigen::Isometry3d& X_BL = ws.X_BL(segment.link);
    const bool hand = segment.name.find("hand") != std::string::npos;
    for (const control::Primitive& primitive : segment.primitives) {
      occluders.push_back({X_BL * primitive.a, X_BL * primitive.b, primitive.radius,
                           hand ? kHandAlbedo : kCoverAlbedo});
    }
  }
  return occluders;
}

}  // namespace pointguard::robot_sim
