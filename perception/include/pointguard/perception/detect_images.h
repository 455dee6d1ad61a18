#pragma once
// `pointguard detect IMAGE...`: AprilTag detections of image files as JSON lines.
#include <filesystem>
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "pointguard/calibration/apriltag_detector.h"

namespace pointguard::perception {

// {family, id, hamming, decision_margin, center: [x, y], corners: [[x, y] x4]}, pixels.
nlohmann::json TagDetectionToJson(const calibration::TagDetection& detection);

// One line per image: {image, width, height, detections: [...]} on `out`. An image that
// cannot be read is named on `err` and skipped. Returns the exit code: 0 when every image
// was read, 1 otherwise.
int DetectImages(const std::vector<std::filesystem::path>& images,
                 const calibration::AprilTagDetectorSettings& settings, std::ostream& out,
                 std::ostream& err);

}  // namespace pointguard::perception
