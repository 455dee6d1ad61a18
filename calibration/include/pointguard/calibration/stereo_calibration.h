#pragma once
// Stereo calibration from image pairs of a board: subpixel corners, each camera calibrated on
// its own (cv::calibrateCamera, k3 = 0), then the stereo extrinsics (cv::stereoCalibrate),
// outlier views dropped, then rectification and its epipolar error.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pointguard/calibration/board.h"
#include "pointguard/calibration/camera_model.h"
#include "pointguard/calibration/stereo_rectification.h"

namespace pointguard::calibration {

struct StereoImagePair {
  std::filesystem::path left, right;
};

// One image pair and what was found in it.
struct StereoView {
  StereoImagePair files;
  BoardObservation left, right;
};

// Called after each pair: (pairs done, pairs in total).
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;
// Called with each image and its observation, e.g. to save corner images.
using ObservationCallback = std::function<void(const std::filesystem::path& image_path,
                                               const cv::Mat& image,
                                               const BoardObservation& observation)>;

// Invariant: every image of every view has size image_size.
struct DetectedViews {
  cv::Size image_size;  // [px]
  std::vector<StereoView> views;
};

// Reads each pair and finds the board in both images. Throws std::runtime_error naming the
// file for an unreadable image, and naming both files when an image's size differs from the
// first one's.
DetectedViews DetectBoardInPairs(const CalibrationBoard& board,
                                 const std::vector<StereoImagePair>& pairs,
                                 const ProgressCallback& progress = {},
                                 const ObservationCallback& on_observation = {});

struct StereoCalibrationOptions {
  // Pairs with the board found in both images needed, after outliers are dropped.
  int min_views = 6;
  // A view whose RMS exceeds kOutlierFactor times the median view RMS (and
  // min_outlier_rms_px) is dropped and the calibration redone.
  double outlier_factor = 3.0;
  double min_outlier_rms_px = 1.0;  // [px]
  // After the extrinsics with the intrinsics held fixed, refine everything jointly (the
  // stereo constraint pins the intrinsics better than either camera alone).
  bool refine_intrinsics = true;
  double rectify_alpha = 0.0;  // see RectifyStereo
};

// Invariant: when used, rms_px^2 == (rms_left_px^2 + rms_right_px^2) / 2 (equal point counts).
struct StereoViewReport {
  StereoImagePair files;
  bool found_left = false, found_right = false;
  int points = 0;             // board points seen in both images
  bool used = false;
  std::string drop_reason;    // why the view is not used; empty when used
  double rms_left_px = 0;     // reprojection RMS in the final model [px]; 0 when not used
  double rms_right_px = 0;
  double rms_px = 0;          // over both images [px]
};

// Invariant: rig.X_BC0 is the identity (B = C0) and rig.X_BC1 = X_C0C1, lengths in the board's
// unit; rms_px is the RMS of all reprojection residuals of the used views in both cameras.
struct StereoCalibrationResult {
  StereoRig rig;
  StereoRectification rectification;
  double rms_px = 0;                 // stereo reprojection RMS [px]
  double rms_left_mono_px = 0;       // each camera calibrated on its own [px]
  double rms_right_mono_px = 0;
  double rectified_epipolar_px = 0;  // mean |v0 - v1| of the used corners after rectification
  double baseline = 0;               // |p_C0C1| [board unit]
  int views_used = 0;
  std::vector<StereoViewReport> views;  // one per input pair, in input order
};

// Throws std::runtime_error when no view has the board in both images, or when fewer than
// options.min_views views are usable.
StereoCalibrationResult CalibrateStereo(const CalibrationBoard& board, const DetectedViews& detected,
                                        const StereoCalibrationOptions& options = {});

}  // namespace pointguard::calibration
