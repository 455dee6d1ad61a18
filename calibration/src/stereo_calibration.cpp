#include "pointguard/calibration/stereo_calibration.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "yaml_util.h"

namespace pointguard::calibration {

namespace {

// Fewest board points in both images for a view to constrain a pose well.
constexpr int kMinCommonPoints = 8;

std::string Px(double value) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value << " px";
  return out.str();
}

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

cv::Mat ReadGrey(const std::filesystem::path& path) {
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::runtime_error(path.string() + ": cannot read the image");
  if (image.depth() != CV_8U) {
    throw std::runtime_error(path.string() + ": not an 8-bit image (OpenCV depth " +
                             std::to_string(image.depth()) + ")");
  }
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  }
  return grey;
}

// findChessboardCorners orders the corners of a board up to a 180-degree turn. Cameras of a
// rig look the same way, so the right image's first-to-last corner direction must agree
// with the left image's; turn the right ordering round when it does not.
void AlignChessboardOrder(const BoardObservation& left, BoardObservation& right) {
  if (!left.found() || !right.found()) return;
  const cv::Point2f d_left = left.corners_px.back() - left.corners_px.front();
  const cv::Point2f d_right = right.corners_px.back() - right.corners_px.front();
  if (d_left.dot(d_right) < 0) std::reverse(right.corners_px.begin(), right.corners_px.end());
}

// The board points seen in both images of a view, as OpenCV's parallel arrays.
struct CommonPoints {
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> left, right;
};

CommonPoints Common(const CalibrationBoard& board, const StereoView& view) {
  CommonPoints common;
  std::vector<int> right_index(board.points().size(), -1);
  for (std::size_t i = 0; i < view.right.point_ids.size(); ++i) {
    right_index[static_cast<std::size_t>(view.right.point_ids[i])] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < view.left.point_ids.size(); ++i) {
    const int id = view.left.point_ids[i];
    const int j = right_index[static_cast<std::size_t>(id)];
    if (j < 0) continue;
    common.object.push_back(board.points()[static_cast<std::size_t>(id)]);
    common.left.push_back(view.left.corners_px[i]);
    common.right.push_back(view.right.corners_px[static_cast<std::size_t>(j)]);
  }
  return common;
}

CameraModel ToCameraModel(const cv::Mat& K, const cv::Mat& D, const cv::Size& size) {
  CameraModel camera;
  camera.width_px = size.width;
  camera.height_px = size.height;
  camera.fu = K.at<double>(0, 0);
  camera.fv = K.at<double>(1, 1);
  camera.cu = K.at<double>(0, 2);
  camera.cv = K.at<double>(1, 2);
  for (int i = 0; i < 4; ++i) camera.distortion[static_cast<std::size_t>(i)] = D.at<double>(i);
  return camera;
}

struct StereoSolution {
  cv::Mat K0, D0, K1, D1, R, T;
  double rms_left_mono_px = 0, rms_right_mono_px = 0, rms_px = 0;
  cv::Mat per_view_errors;  // N x 2, RMS of each view in each camera [px]
};

StereoSolution Solve(const std::vector<CommonPoints>& views, const cv::Size& size,
                     bool refine_intrinsics) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  for (const CommonPoints& view : views) {
    object.push_back(view.object);
    left.push_back(view.left);
    right.push_back(view.right);
  }
  StereoSolution s;
  // k3 stays 0: the rig model (and EuRoC's radial-tangential) has k1, k2, p1, p2 only.
  const int mono_flags = cv::CALIB_FIX_K3;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12);
  std::vector<cv::Mat> rvecs, tvecs;
  s.rms_left_mono_px = cv::calibrateCamera(object, left, size, s.K0, s.D0, rvecs, tvecs,
                                           mono_flags, criteria);
  s.rms_right_mono_px = cv::calibrateCamera(object, right, size, s.K1, s.D1, rvecs, tvecs,
                                            mono_flags, criteria);
  cv::Mat E, F;
  s.rms_px = cv::stereoCalibrate(object, left, right, s.K0, s.D0, s.K1, s.D1, size, s.R, s.T, E,
                                 F, s.per_view_errors, cv::CALIB_FIX_INTRINSIC, criteria);
  if (refine_intrinsics) {
    s.rms_px = cv::stereoCalibrate(
        object, left, right, s.K0, s.D0, s.K1, s.D1, size, s.R, s.T, E, F, s.per_view_errors,
        cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_USE_EXTRINSIC_GUESS | cv::CALIB_FIX_K3, criteria);
  }
  return s;
}

}  // namespace

DetectedViews DetectBoardInPairs(const CalibrationBoard& board,
                                 const std::vector<StereoImagePair>& pairs,
                                 const ProgressCallback& progress,
                                 const ObservationCallback& on_observation) {
  DetectedViews detected;
  BoardDetector detector(board);
  std::filesystem::path first_image;
  const auto check_size = [&](const std::filesystem::path& path, const cv::Mat& image) {
    if (first_image.empty()) {
      first_image = path;
      detected.image_size = image.size();
    } else if (image.size() != detected.image_size) {
      throw std::runtime_error(path.string() + ": image size " + SizeText(image.size()) +
                               " differs from " + SizeText(detected.image_size) + " of " +
                               first_image.string() + "; all images must have one size");
    }
  };
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    StereoView& view = detected.views.emplace_back();
    view.files = pairs[i];
    const cv::Mat left = ReadGrey(pairs[i].left);
    check_size(pairs[i].left, left);
    const cv::Mat right = ReadGrey(pairs[i].right);
    check_size(pairs[i].right, right);
    view.left = detector.Detect(left);
    view.right = detector.Detect(right);
    if (board.is_chessboard()) AlignChessboardOrder(view.left, view.right);
    if (on_observation) {
      on_observation(pairs[i].left, left, view.left);
      on_observation(pairs[i].right, right, view.right);
    }
    if (progress) progress(i + 1, pairs.size());
  }
  return detected;
}

StereoCalibrationResult CalibrateStereo(const CalibrationBoard& board, const DetectedViews& detected,
                                        const StereoCalibrationOptions& options) {
  StereoCalibrationResult result;
  std::vector<CommonPoints> common(detected.views.size());
  std::vector<std::size_t> used;  // indices of the views in the current solution
  int found_any = 0;
  for (std::size_t i = 0; i < detected.views.size(); ++i) {
    const StereoView& view = detected.views[i];
    StereoViewReport& report = result.views.emplace_back();
    report.files = view.files;
    report.found_left = view.left.found();
    report.found_right = view.right.found();
    found_any += report.found_left || report.found_right ? 1 : 0;
    common[i] = Common(board, view);
    report.points = static_cast<int>(common[i].object.size());
    if (!report.found_left || !report.found_right) {
      report.drop_reason = !report.found_left && !report.found_right ? "board not found in either image"
                           : !report.found_left                      ? "board not found in the left image"
                                                                      : "board not found in the right image";
    } else if (report.points < kMinCommonPoints) {
      report.drop_reason = std::to_string(report.points) + " board points in both images, need " +
                           std::to_string(kMinCommonPoints);
    } else {
      used.push_back(i);
    }
  }
  if (used.empty()) {
    throw std::runtime_error(
        "no " + board.Describe() + " found in both images of any of the " +
        std::to_string(detected.views.size()) + " pairs (found in one image of " +
        std::to_string(found_any) + "); check the board size (inner corners for a chessboard)");
  }
  const auto require_views = [&](const std::string& why) {
    if (static_cast<int>(used.size()) < options.min_views) {
      throw std::runtime_error("only " + std::to_string(used.size()) + " usable pairs " + why +
                               ", need at least " + std::to_string(options.min_views) +
                               ": capture more pairs with the whole board in both images");
    }
  };
  require_views("(board found in both images)");

  // Solve, drop the single worst view if it is an outlier, repeat.
  StereoSolution solution;
  for (;;) {
    std::vector<CommonPoints> views;
    for (std::size_t i : used) views.push_back(common[i]);
    solution = Solve(views, detected.image_size, options.refine_intrinsics);
    std::vector<double> view_rms;
    for (int k = 0; k < solution.per_view_errors.rows; ++k) {
      const double e0 = solution.per_view_errors.at<double>(k, 0);
      const double e1 = solution.per_view_errors.at<double>(k, 1);
      view_rms.push_back(std::sqrt(0.5 * (e0 * e0 + e1 * e1)));
    }
    std::vector<double> sorted = view_rms;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                     sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double threshold = std::max(options.outlier_factor * median, options.min_outlier_rms_px);
    const auto worst = std::max_element(view_rms.begin(), view_rms.end());
    if (*worst <= threshold) {
      for (std::size_t k = 0; k < used.size(); ++k) {
        StereoViewReport& report = result.views[used[k]];
        report.used = true;
        report.rms_left_px = solution.per_view_errors.at<double>(static_cast<int>(k), 0);
        report.rms_right_px = solution.per_view_errors.at<double>(static_cast<int>(k), 1);
        report.rms_px = view_rms[k];
      }
      break;
    }
    const std::size_t k = static_cast<std::size_t>(worst - view_rms.begin());
    result.views[used[k]].drop_reason = "outlier: RMS " + Px(*worst) + " above " + Px(threshold) +
                                        " (" + FormatDouble(options.outlier_factor) +
                                        " x median " + Px(median) + ")";
    used.erase(used.begin() + static_cast<std::ptrdiff_t>(k));
    require_views("after dropping outliers");
  }

  StereoRig& rig = result.rig;
  rig.cam0 = ToCameraModel(solution.K0, solution.D0, detected.image_size);
  rig.cam1 = ToCameraModel(solution.K1, solution.D1, detected.image_size);
  // OpenCV's (R, T) maps C0 coordinates into C1: it is X_C1C0.
  Eigen::Isometry3d X_C1C0 = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X_C1C0.linear()(r, c) = solution.R.at<double>(r, c);
    X_C1C0.translation()(r) = solution.T.at<double>(r);
  }
  rig.X_BC0 = Eigen::Isometry3d::Identity();
  rig.X_BC1 = X_C1C0.inverse();
  result.rms_px = solution.rms_px;
  result.rms_left_mono_px = solution.rms_left_mono_px;
  result.rms_right_mono_px = solution.rms_right_mono_px;
  result.baseline = rig.BaselineM();
  result.views_used = static_cast<int>(used.size());
  result.rectification = RectifyStereo(rig, options.rectify_alpha);

  std::vector<Eigen::Vector2d> uv0, uv1;
  for (std::size_t i : used) {
    for (std::size_t k = 0; k < common[i].left.size(); ++k) {
      uv0.emplace_back(common[i].left[k].x, common[i].left[k].y);
      uv1.emplace_back(common[i].right[k].x, common[i].right[k].y);
    }
  }
  result.rectified_epipolar_px = RectifiedEpipolarErrorPx(rig, result.rectification, uv0, uv1);
  return result;
}

}  // namespace pointguard::calibration
