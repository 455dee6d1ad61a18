#pragma once
// The 10 Hz perception step: stereo tag detection (full frame, or windows around the
// predicted targets), then the tracker's measurement update.
//
// ROI mode: while every target is tracking, each eye is searched only in a window around
// where the target's tag card projects at the frame time (tracker prediction, last seen
// orientation, 3-sigma position uncertainty, a pixel margin), aligned to libapriltag's
// threshold tiles, and searched at the coarsest quad decimation that still leaves every tag
// cell min_cell_px_decimated pixels (never finer than the detector's own). The whole frame is searched every `full_frame_every` frames and whenever
// a target is not tracking (coasting or lost), so a lost target is found again wherever it is.
#include <array>
#include <cstdint>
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
  bool PlanWindows(std::int64_t t_ns);

  TargetPerceptionSettings settings_;
  StereoTagDetector detector_;
  Tracker tracker_;
  std::vector<Eigen::Matrix3d> R_BT_;  // last seen orientation of each target
  std::size_t frames_ = 0;
  PerceptionFrame last_;
};

}  // namespace pointguard::perception
