#pragma once
// What `pointguard calibrate --out DIR` writes:
//   DIR/cam0/sensor.yaml, DIR/cam1/sensor.yaml   EuRoC sensor files, B = cam0
//   DIR/cam0/camera_info.yaml, DIR/cam1/...      ROS camera_info (rectified stereo)
//   DIR/calibration.json                         the report (CalibrationReportJson)
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "pointguard/calibration/board.h"
#include "pointguard/calibration/stereo_calibration.h"

namespace pointguard::calibration {

// rms_px, rectified_epipolar_px, baseline (board unit), views_used (count), views_dropped
// ([{left, right, reason}]), views (every pair with its errors), the board, both cameras and
// X_C0C1.
nlohmann::ordered_json CalibrationReportJson(const CalibrationBoard& board,
                                     const StereoCalibrationResult& result);

struct CalibrationOutputOptions {
  std::string camera_name = "stereo";  // camera_info names are <name>/left and <name>/right
  double rate_hz = 0;                  // sensor.yaml rate_hz; 0 = not known
};

void WriteCalibrationOutputs(const std::filesystem::path& dir, const CalibrationBoard& board,
                             const StereoCalibrationResult& result,
                             const CalibrationOutputOptions& options = {});

}  // namespace pointguard::calibration
