#pragma once
// A single-image AprilTag detector: an RAII wrapper over libapriltag's apriltag_detector_t.
// One detector per thread (libapriltag's detector is not re-entrant); each owns its family.
//
// Pixel convention: libapriltag's own, i.e. exactly the numbers apriltag_detection_t holds
// (the upstream reference files compare against those), in the coordinates of the full image
// even when a sub-window is searched.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

struct apriltag_detector;

namespace pointguard::calibration {

class TagFamily;

// libapriltag checks neither setting and reads or writes outside its buffers beyond them:
// decimation must leave a few pixels of the image, and the blur kernel (4 sigma) fit in it.
inline constexpr float kMaxQuadDecimate = 32;  // a 640x480 image decimates to 20x15 px
inline constexpr float kMaxQuadSigma = 20;     // [px] as `generate --blur`
// The most bits a decode may correct: libapriltag builds its decode tables up to 3.
inline constexpr int kMaxHamming = 3;

// Detector settings. The defaults are libapriltag's own (apriltag_detector_create() and
// apriltag_detector_add_family()); a test checks that they stay equal.
struct AprilTagDetectorSettings {
  std::string family = "tag36h11";  // see TagFamily for the supported names
  float quad_decimate = 2.0f;       // quad search on an image decimated by this factor (1..32)
  float quad_sigma = 0.0f;          // Gaussian blur of the segmented image [px] (0..20); 0 = none
  bool refine_edges = true;         // snap quad edges to strong gradients at full resolution
  double decode_sharpening = 0.25;  // sharpening of the sampled payload (dimensionless)
  int nthreads = 1;                 // worker threads inside one detection call
  int max_hamming = 2;              // bits the decoder may correct (0..3; 3 needs much memory)
};

// Throws std::invalid_argument naming the field and the value when a setting is out of range.
void ValidateAprilTagDetectorSettings(const AprilTagDetectorSettings& settings);

// One decoded tag.
// Invariant: corners_px wind the way libapriltag returns them (apriltag_detection_t::p: the
// tag's (-1,1), (1,1), (1,-1), (-1,-1) corners of its homography), and center_px is the
// image of the tag centre under that homography.
struct TagDetection {
  std::string family;
  int id = -1;
  int hamming = 0;                           // corrected bits
  double decision_margin = 0;                // mean |bit intensity - threshold| [grey levels]
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, 4> corners_px{};
};

class AprilTagDetector {
 public:
  // Throws std::invalid_argument on invalid settings (family name, ranges).
  explicit AprilTagDetector(const AprilTagDetectorSettings& settings = {});
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;
  AprilTagDetector(AprilTagDetector&&) noexcept;
  AprilTagDetector& operator=(AprilTagDetector&&) noexcept;

  const AprilTagDetectorSettings& settings() const { return settings_; }

  // Detects tags in a CV_8UC1 image (any step; no copy is made). An empty image, or one of
  // another type, gives no detections: it is the caller's job to convert to grey. So does an
  // image too small for the search: under 4 px a side once decimated, or under half the blur
  // kernel (2 quad_sigma + 1 px).
  std::vector<TagDetection> Detect(const cv::Mat& grey);
  // Detects only inside `window` (clipped to the image); coordinates stay those of `grey`.
  std::vector<TagDetection> Detect(const cv::Mat& grey, const cv::Rect& window);
  // The same with this call's quad decimation (1..32) instead of the settings' one: one
  // detector serves every decimation, so its decode table (~0.1 s to build for 2 corrected
  // bits) is built once.
  std::vector<TagDetection> Detect(const cv::Mat& grey, const cv::Rect& window, float quad_decimate);

 private:
  AprilTagDetectorSettings settings_;
  std::unique_ptr<TagFamily> family_;
  apriltag_detector* detector_ = nullptr;
};

}  // namespace pointguard::calibration
