#include "pointguard/calibration/sensor_yaml.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "yaml_util.h"

namespace pointguard::calibration {

namespace {

constexpr double kRigidTolerance = 1e-6;  // |R^T R - I|, |det R - 1|: EuRoC prints 12 digits
constexpr double kMinBaselineM = 1e-3;   // a stereo rig's cameras 1 mm apart at least

Eigen::Isometry3d ReadPose(const YamlFile& file, const YAML::Node& root, const std::string& field) {
  int cols = 4;
  const std::vector<double> data = file.Matrix(root, field, 4, &cols);
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = data[static_cast<std::size_t>(i)];
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  const bool bottom_row_ok = (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() < kRigidTolerance;
  if (orthogonality > kRigidTolerance || std::abs(R.determinant() - 1.0) > kRigidTolerance ||
      !bottom_row_ok) {
    std::ostringstream what;
    what << "not a rigid transform (|R^T R - I| = " << orthogonality
         << ", det R = " << R.determinant() << ", last row [" << T.row(3) << "])";
    throw file.Error(field, what.str());
  }
  // Project onto SO(3) so that the 12-digit rotations of real files compose exactly.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  X.translation() = T.topRightCorner<3, 1>();
  return X;
}

}  // namespace

CameraSensor ReadSensorYaml(const std::filesystem::path& path) {
  const YamlFile file(path);
  const YAML::Node& root = file.root();
  CameraSensor sensor;
  if (root["sensor_type"]) {
    const std::string type = file.String(root, "sensor_type");
    if (type != "camera") throw file.Error("sensor_type", "'" + type + "', expected 'camera'");
  }
  if (root["comment"]) sensor.comment = file.String(root, "comment");
  sensor.X_BS = ReadPose(file, root, "T_BS");
  sensor.rate_hz = file.Double(root, "rate_hz");
  if (sensor.rate_hz < 0) throw file.Error("rate_hz", FormatDouble(sensor.rate_hz) + " is negative");

  const std::vector<double> resolution = file.Doubles(root, "resolution", 2);
  for (int i = 0; i < 2; ++i) {
    const double v = resolution[static_cast<std::size_t>(i)];
    if (v <= 0 || v != std::floor(v) || v > 1e6) {
      throw file.Error("resolution[" + std::to_string(i) + "]",
                       FormatDouble(v) + " is not a positive pixel count");
    }
  }
  CameraModel& camera = sensor.camera;
  camera.width_px = static_cast<int>(resolution[0]);
  camera.height_px = static_cast<int>(resolution[1]);

  const std::string model = file.String(root, "camera_model");
  if (model != "pinhole") throw file.Error("camera_model", "'" + model + "', expected 'pinhole'");
  const std::vector<double> intrinsics = file.Doubles(root, "intrinsics", 4);
  camera.fu = intrinsics[0];
  camera.fv = intrinsics[1];
  camera.cu = intrinsics[2];
  camera.cv = intrinsics[3];
  for (int i = 0; i < 2; ++i) {
    if (!(intrinsics[static_cast<std::size_t>(i)] > 0)) {
      throw file.Error("intrinsics[" + std::to_string(i) + "]",
                       FormatDouble(intrinsics[static_cast<std::size_t>(i)]) +
                           " is not a positive focal length");
    }
  }

  const std::string distortion_model = file.String(root, "distortion_model");
  if (distortion_model != "radial-tangential") {
    throw file.Error("distortion_model", "'" + distortion_model + "', expected 'radial-tangential'");
  }
  const std::vector<double> d = file.Doubles(root, "distortion_coefficients", 4);
  for (std::size_t i = 0; i < 4; ++i) camera.distortion[i] = d[i];
  return sensor;
}

void WriteSensorYaml(const std::filesystem::path& path, const CameraSensor& sensor) {
  const CameraModel& c = sensor.camera;
  const Eigen::Matrix4d T = sensor.X_BS.matrix();
  std::ostringstream out;
  out << "# General sensor definitions.\n"
      << "sensor_type: camera\n"
      << "comment: " << YamlScalar(sensor.comment) << "\n"
      << "\n# Sensor extrinsics wrt. the body-frame.\n"
      << "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) {
      out << FormatDouble(T(r, col));
      if (col < 3) out << ", ";
    }
    out << (r < 3 ? ",\n         " : "]\n");
  }
  out << "\n# Camera specific definitions.\n"
      << "rate_hz: " << FormatDouble(sensor.rate_hz) << "\n"
      << "resolution: [" << c.width_px << ", " << c.height_px << "]\n"
      << "camera_model: pinhole\n"
      << "intrinsics: [" << FormatDouble(c.fu) << ", " << FormatDouble(c.fv) << ", "
      << FormatDouble(c.cu) << ", " << FormatDouble(c.cv) << "] # fu, fv, cu, cv\n"
      << "distortion_model: radial-tangential\n"
      << "distortion_coefficients: [" << FormatDouble(c.distortion[0]) << ", "
      << FormatDouble(c.distortion[1]) << ", " << FormatDouble(c.distortion[2]) << ", "
      << FormatDouble(c.distortion[3]) << "]\n";
  WriteTextFile(path, out.str());
}

StereoRig ReadStereoRig(const std::filesystem::path& cam0_yaml,
                        const std::filesystem::path& cam1_yaml) {
  const CameraSensor s0 = ReadSensorYaml(cam0_yaml);
  const CameraSensor s1 = ReadSensorYaml(cam1_yaml);
  StereoRig rig;
  rig.cam0 = s0.camera;
  rig.cam1 = s1.camera;
  rig.X_BC0 = s0.X_BS;
  rig.X_BC1 = s1.X_BS;
  rig.rate_hz = s0.rate_hz;
  // Cameras at one place see no disparity: depth is undefined and detection silently fails
  // (a cam1/sensor.yaml copied from cam0's is the usual cause).
  if (rig.BaselineM() < kMinBaselineM) {
    throw std::runtime_error(cam1_yaml.string() + ": T_BS: baseline |t_C0C1| to " + cam0_yaml.string() +
                             " is " + FormatDouble(rig.BaselineM()) + " m, under " +
                             FormatDouble(kMinBaselineM) + " m: the cameras are at one place");
  }
  return rig;
}

void WriteStereoRig(const std::filesystem::path& cam0_yaml, const std::filesystem::path& cam1_yaml,
                    const StereoRig& rig) {
  WriteSensorYaml(cam0_yaml, {rig.cam0, rig.X_BC0, rig.rate_hz, "pointguard stereo rig, left camera (cam0)"});
  WriteSensorYaml(cam1_yaml, {rig.cam1, rig.X_BC1, rig.rate_hz, "pointguard stereo rig, right camera (cam1)"});
}

}  // namespace pointguard::calibration
