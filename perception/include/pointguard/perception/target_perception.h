#pragma once
// The 10 Hz perception step: stereo tag detection (full frame, or windows around the
// predicted targets), then the tracker's measurement update.
//
// ROI mode: while every target was sighted in the previous frame, each eye is searched only in
// a window around where the target's tag card projects at the frame time (tracker prediction,
// last seen orientation, 3-sigma position uncertainty, a pixel margin), aligned to
// libapriltag's threshold tiles, and searched at the coarsest quad decimation that still
// leaves every tag cell min_cell_px_decimated pixels (down to full resolution for a small tag).
// Otherwise (and every `full_frame_every` frames) the frame is searched coarse to fine: both
// whole images at the detector's own decimation (near tags), with the windows of the small
// predicted tags; then, for a target still unsighted, one of `fine_search_bands` horizontal
// bands of the left image at full resolution (a different band each such frame: a tag of
// 11 px is found within that many frames wherever it is). Whenever one eye decoded a target
// the other did not, the other eye is searched at full resolution in the band the epipolar
// geometry and the tag's apparent size allow.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/stereo_tag_detector.h"
#include "pointguard/perception/tracker.h"

namespace pointguard::perception {

struct TargetPerceptionSettings {
  StereoTagDetectorSettings detection;
  TrackerSettings tracking;
  bool roi_tracking = true;
  int full_frame_every = 10;  // frames between forced full-frame searches (1 = always full)
  double roi_margin_px = 12;  // added on every side of the predicted card [px]
  // ROI windows decimate up to max_roi_decimate while the predicted tag keeps this many
  // decimated pixels per cell (libapriltag segments a sharp or blurred border reliably
  // down to about 1.5; the rendered heavy-noise random walk loses tags at 1.44).
  double min_cell_px_decimated = 1.8;  // [px]
  int max_roi_decimate = 4;
  // Horizontal bands of the left image searched at full resolution, one a frame, for a target
  // the coarse search missed (0: none, the coarse search alone). Neighbouring bands overlap
  // by fine_band_overlap_px, more than a tag small enough to need them.
  int fine_search_bands = 3;
  int fine_band_overlap_px = 64;
  bool epipolar_search = true;  // the other eye's epipolar band where one eye saw a target
};

void ValidateTargetPerceptionSettings(const TargetPerceptionSettings& settings);

// One processed frame.
// Invariant: targets[i] is tracker target i (targets0 order) predicted to detection.t_ns;
// update is kOutOfOrder when the frame was older than the previous one (and then ignored).
struct PerceptionFrame {
  StereoDetection detection;
  std::vector<TrackedTarget> targets;
  UpdateStatus update = UpdateStatus::kOk;
  std::array<std::vector<SearchWindow>, 2> windows;  // searched windows (empty: full frame)
};

class TargetPerception {
 public:
  TargetPerception(const calibration::StereoRig& rig, const datasets::TargetsDescription& targets,
                   const TargetPerceptionSettings& settings = {});

  const PerceptionFrame& Process(const datasets::StereoFrame& frame);

  const Tracker& tracker() const { return tracker_; }
  const StereoTagDetector& detector() const { return detector_; }
  const TargetPerceptionSettings& settings() const { return settings_; }
  const PerceptionFrame& last() const { return last_; }

 private:
  // Plans last_.windows for the frame at t_ns; returns false when the whole frame must be
  // searched coarsely (the windows planned then are the small tags' fine windows).
  bool PlanWindows(std::int64_t t_ns);
  // The window of target i's card in `eye` at t_ns and its decimation; nullopt when the card
  // does not project.
  std::optional<SearchWindow> CardWindow(std::size_t i, int eye, const TrackedTarget& target) const;
  // Fine and epipolar searches for the targets the first search did not triangulate.
  void SearchMissed(const datasets::StereoFrame& frame, bool full);
  void EpipolarSearch(const datasets::StereoFrame& frame);

  TargetPerceptionSettings settings_;
  StereoTagDetector detector_;
  Tracker tracker_;
  std::vector<Eigen::Matrix3d> R_BT_;  // last seen orientation of each target
  std::size_t frames_ = 0;
  std::size_t fine_searches_ = 0;  // bands searched so far (the next band is this one mod N)
  PerceptionFrame last_;
};

}  // namespace pointguard::perception
