#include "pointguard/perception/detect_images.h"

#include "pointguard/datasets/grey_image.h"

namespace pointguard::perception {

nlohmann::json TagDetectionToJson(const calibration::TagDetection& detection) {
  nlohmann::json corners = nlohmann::json::array();
  for (const Eigen::Vector2d& corner : detection.corners_px) {
    corners.push_back({corner.x(), corner.y()});
  }
  return {{"family", detection.family},
          {"id", detection.id},
          {"hamming", detection.hamming},
          {"decision_margin", detection.decision_margin},
          {"center", {detection.center_px.x(), detection.center_px.y()}},
          {"corners", std::move(corners)}};
}

int DetectImages(const std::vector<std::filesystem::path>& images,
                 const calibration::AprilTagDetectorSettings& settings, std::ostream& out,
                 std::ostream& err) {
  calibration::AprilTagDetector detector(settings);
  int exit_code = 0;
  for (const std::filesystem::path& path : images) {
    // ReadGreyImage, not cv::imread: OpenCV throws for some headers (60000x60000), which
    // ended the batch without naming the file.
    cv::Mat grey;
    if (!datasets::ReadGreyImage(path, grey)) {
      err << path.string() << ": cannot be read as an image (missing, unreadable or corrupt)\n";
      exit_code = 1;
      continue;
    }
    nlohmann::json detections = nlohmann::json::array();
    for (const calibration::TagDetection& detection : detector.Detect(grey)) {
      detections.push_back(TagDetectionToJson(detection));
    }
    const nlohmann::json line = {{"image", path.string()},
                                 {"width", grey.cols},
                                 {"height", grey.rows},
                                 {"detections", std::move(detections)}};
    out << line.dump() << '\n' << std::flush;
  }
  return exit_code;
}

}  // namespace pointguard::perception
