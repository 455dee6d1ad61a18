#pragma once
// ROS sensor_msgs/CameraInfo YAML, in the layout of ROS's camera_calibration_parsers (what
// camera drivers load with camera_info_url):
//   image_width, image_height, camera_name,
//   camera_matrix {rows: 3, cols: 3, data}, distortion_model,
//   distortion_coefficients {rows: 1, cols: N, data}, rectification_matrix {3x3},
//   projection_matrix {3x4}
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/calibration/stereo_rectification.h"

namespace pointguard::calibration {

// Invariant (as written by this project): distortion_model "plumb_bob" with
// D = [k1, k2, p1, p2, 0] (k3 = 0: the radial-tangential model), R the camera's rectifying
// rotation and P its rectified projection, P(0, 3) = -f * baseline for the right camera.
struct CameraInfo {
  std::string camera_name;
  int image_width = 0;   // [px]
  int image_height = 0;  // [px]
  cv::Matx33d K = cv::Matx33d::eye();  // camera_matrix [px]
  std::string distortion_model = "plumb_bob";
  std::vector<double> D;               // distortion_coefficients
  cv::Matx33d R = cv::Matx33d::eye();  // rectification_matrix
  cv::Matx34d P;                       // projection_matrix [px]
};

CameraInfo MakeCameraInfo(const std::string& camera_name, const CameraModel& camera,
                          const cv::Matx33d& R, const cv::Matx34d& P);
// Left (cam0) and right (cam1) camera_info of a rectified rig.
std::array<CameraInfo, 2> MakeStereoCameraInfo(const StereoRig& rig,
                                               const StereoRectification& rectification,
                                               const std::string& left_name,
                                               const std::string& right_name);

// The camera model of a camera_info: needs plumb_bob with k3 = 0 (or 4 coefficients).
// Throws std::runtime_error naming `source` and the field otherwise.
CameraModel ToCameraModel(const CameraInfo& info, const std::string& source);

// Throws std::runtime_error naming the file, the field and the value on malformed input.
void WriteCameraInfoYaml(const std::filesystem::path& path, const CameraInfo& info);
CameraInfo ReadCameraInfoYaml(const std::filesystem::path& path);

}  // namespace pointguard::calibration
