#pragma once
// Stereo AprilTag measurement: detect in both images (full frame or windows), filter,
// refine the corners, match by id, check the epipolar geometry and the disparity sign, and
// fit the tag's square to both views for the target position p_BT.
#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "pointguard/calibration/apriltag_detector.h"
#include "pointguard/calibration/camera_model.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/corner_refinement.h"
#include "pointguard/perception/tag_pose.h"
#include "pointguard/perception/tag_template_fit.h"

namespace pointguard::perception {

struct StereoTagDetectorSettings {
  // libapriltag's settings; the family always comes from targets0 (the `family` here is
  // overwritten).
  calibration::AprilTagDetectorSettings detector;
  CornerRefinementSettings refinement;  // tags with cells of template_fit.max_cell_px and more
  TagTemplateSettings template_fit;      // smaller tags: their whole decoded pattern is fitted
  StereoTagFitSettings fit;
  double min_decision_margin = 20;    // weaker decodes are dropped [grey levels]
  int max_hamming = 1;                // decodes with more corrected bits are dropped
  double max_epipolar_error_px = 2.0; // worst corner's distance from its epipolar line [px]
  double min_depth_m = 0.05;          // nearer (or behind) is rejected [m], along C0's z
  double max_depth_m = 6.0;           // further is rejected [m]
  double max_fit_rms_px = 1.5;        // a worse joint fit means the views disagree [px]
};

// Throws std::invalid_argument naming the field and value when a setting is out of range.
void ValidateStereoTagDetectorSettings(const StereoTagDetectorSettings& settings);

enum class SightingStatus {
  kTriangulated,      // p_BT is valid
  kLeftOnly,          // seen by cam0 only (occluded or out of view for cam1)
  kRightOnly,         // seen by cam1 only
  kEpipolarMismatch,  // the two views do not lie on each other's epipolar lines
  kNegativeDepth,     // rays meet behind a camera (disparity of the wrong sign) or too near
  kOutOfRange,        // further than max_depth_m
  kInconsistentFit,   // the square fits the two views badly (max_fit_rms_px)
};
std::string_view SightingStatusName(SightingStatus status);

// What one stereo frame says about one target id.
// Invariant: status == kTriangulated  =>  p_BT == X_BT.translation() is the tag centre in B,
// depth_m > 0 its z in C0, covariance_p_BT the covariance of p_BT [m^2] and rms_px the fit's
// reprojection rms; seen[e] says whether eye e (0 = left) decoded the id, and corners_px[e]
// are that eye's refined corner pixels (libapriltag's order) when it did.
struct TagSighting {
  int id = -1;
  SightingStatus status = SightingStatus::kLeftOnly;
  std::array<bool, 2> seen{false, false};
  std::array<Corners2d, 2> corners_px{};
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d covariance_p_BT = Eigen::Matrix3d::Zero();
  double depth_m = 0;
  double epipolar_error_px = 0;
  double rms_px = 0;
};

// All sightings of one stereo frame, one per target id seen by at least one eye, by id.
struct StereoDetection {
  std::int64_t t_ns = 0;
  std::size_t index = 0;
  bool full_frame = true;  // false: only the given windows were searched
  std::vector<TagSighting> sightings;
  int ignored_detections = 0;  // decoded ids that are not targets
  int weak_detections = 0;     // target ids dropped on decision margin or Hamming distance

  const TagSighting* Find(int id) const;
};

// A window of one eye's image to search, and libapriltag's quad decimation there.
struct SearchWindow {
  cv::Rect rect;            // [px], clipped to the image
  float quad_decimate = 0;  // 0: the detector settings' own
};

class StereoTagDetector {
 public:
  // Throws std::invalid_argument on invalid settings or a targets0 family libapriltag lacks.
  StereoTagDetector(const calibration::StereoRig& rig, const datasets::TargetsDescription& targets,
                    const StereoTagDetectorSettings& settings = {});

  // Searches both whole images.
  StereoDetection Detect(const datasets::StereoFrame& frame);
  // Searches only `windows[e]` in eye e (clipped to the image).
  StereoDetection Detect(const datasets::StereoFrame& frame,
                         const std::array<std::span<const cv::Rect>, 2>& windows);
  // The same, each window with its own decimation (a near tag is found as surely, and several
  // times faster, in an image decimated more than the detector's default).
  StereoDetection Detect(const datasets::StereoFrame& frame,
                         const std::array<std::span<const SearchWindow>, 2>& windows);
  // Searches more windows of the frame `result` came from (the latest Detect), keeping what
  // was found there, and matches both eyes again: a coarse-to-fine search of one frame.
  void Extend(const datasets::StereoFrame& frame,
              const std::array<std::span<const SearchWindow>, 2>& windows, StereoDetection& result);

  const calibration::StereoRig& rig() const { return rig_; }
  const datasets::TargetsDescription& targets() const { return targets_; }
  const StereoTagDetectorSettings& settings() const { return settings_; }
  int cells_across_border() const { return cells_across_border_; }
  int cells_total() const { return cells_total_; }

 private:
  struct EyeDetection {
    int id;
    Corners2d px;  // refined, distorted
    Corners2d xy;  // refined, undistorted normalised
    int refined_edges;
    double edge_rms;  // [grey levels]
  };
  // Appends to `out` (a tag found twice keeps its better quad).
  void DetectEye(int eye, const cv::Mat& image, std::span<const SearchWindow> windows, bool full,
                 std::vector<EyeDetection>& out, StereoDetection& result);
  void Match(StereoDetection& result) const;
  // Whether a detection is refined by its template (cells under template_fit.max_cell_px);
  // `refinement.enabled` false keeps the detector's corners for every size.
  bool SmallTag(const Corners2d& corners_px) const;
  const TagTemplate& Template(int id) const;  // id is a target's
  double EpipolarErrorPx(const Corners2d& xy0, const Corners2d& xy1) const;

  calibration::StereoRig rig_;
  datasets::TargetsDescription targets_;
  StereoTagDetectorSettings settings_;
  // One detector for both eyes (searched one after the other) and every window decimation:
  // building one costs ~0.1 s (libapriltag's decode table).
  calibration::AprilTagDetector detector_;
  std::array<UndistortedPixelMap, 2> undistorted_;  // per eye, for the corner refinement
  Eigen::Isometry3d X_C0C1_, X_C1C0_;
  Eigen::Matrix3d E_;  // essential matrix: xy1^T E xy0 = 0
  int cells_across_border_ = 8, cells_total_ = 10;
  std::vector<std::pair<int, TagTemplate>> templates_;  // per target id, its bitmap
  std::array<std::vector<EyeDetection>, 2> eyes_;
};

}  // namespace pointguard::perception
