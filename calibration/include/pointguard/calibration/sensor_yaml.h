#pragma once
// ASL/EuRoC camera sensor.yaml files (the layout in docs/architecture.md):
//   sensor_type: camera, comment, T_BS {cols: 4, rows: 4, data: [16 row-major]}, rate_hz,
//   resolution: [w, h], camera_model: pinhole, intrinsics: [fu, fv, cu, cv],
//   distortion_model: radial-tangential, distortion_coefficients: [k1, k2, p1, p2]
// Real EuRoC files start with a `%YAML:1.0` line that yaml-cpp rejects; the reader accepts it.
#include <filesystem>
#include <string>

#include "pointguard/calibration/camera_model.h"

namespace pointguard::calibration {

struct CameraSensor {
  CameraModel camera;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  // sensor (optical frame) in B
  double rate_hz = 0;
  std::string comment;
};

// Throws std::runtime_error naming the file, the field and the value on malformed input:
// a missing field, a matrix of the wrong size, a non-finite number, a non-rigid T_BS, an
// unsupported camera or distortion model, a non-positive resolution or focal length.
CameraSensor ReadSensorYaml(const std::filesystem::path& path);
void WriteSensorYaml(const std::filesystem::path& path, const CameraSensor& sensor);

// DIR/cam0/sensor.yaml + DIR/cam1/sensor.yaml <-> StereoRig.
StereoRig ReadStereoRig(const std::filesystem::path& cam0_yaml,
                        const std::filesystem::path& cam1_yaml);
void WriteStereoRig(const std::filesystem::path& cam0_yaml, const std::filesystem::path& cam1_yaml,
                    const StereoRig& rig);

}  // namespace pointguard::calibration
