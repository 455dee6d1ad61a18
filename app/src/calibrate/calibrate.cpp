#include "pointguard/app/calibrate/calibrate.h"

#include <glob.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/app/progress_bar.h"
#include "pointguard/calibration/calibration_output.h"
#include "pointguard/calibration/stereo_calibration.h"

namespace pointguard::app {

namespace {

constexpr double kMetresPerInch = 0.0254;
constexpr int kMaxBoardImageSide = 30000;  // [px] beyond this the board is a typo
// Inner corners a side: OpenCV's chessboard finder needs 2, and 100 is already a typo.
constexpr int kMinChessboardCorners = 2;
constexpr int kMaxChessboardCorners = 100;

void WriteImage(const std::filesystem::path& path, const cv::Mat& image) {
  std::filesystem::create_directories(path.parent_path());
  if (!cv::imwrite(path.string(), image)) throw std::runtime_error(path.string() + ": cannot write");
}

// The size of board.Render(px_per_unit) [px], without rendering: its quiet zone is as wide
// beyond the outermost points as before the first.
cv::Size2d RenderedSize(const calibration::CalibrationBoard& board, double px_per_unit) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  cv::Point2d low(kInf, kInf), high(-kInf, -kInf);
  for (const cv::Point3f& point : board.points()) {
    // Pixel edges, not RenderedPixel's centres.
    const cv::Point2d px = board.RenderedPixel(point, px_per_unit) + cv::Point2d(0.5, 0.5);
    low = {std::min(low.x, px.x), std::min(low.y, px.y)};
    high = {std::max(high.x, px.x), std::max(high.y, px.y)};
  }
  return {high.x + low.x, high.y + low.y};
}

int MakeBoard(const calibration::CalibrationBoard& board, const CalibrateOptions& options,
              std::ostream& out) {
  if (!(options.dpi > 0 && std::isfinite(options.dpi))) {
    throw std::invalid_argument("--dpi: " + std::to_string(options.dpi) + " is not positive");
  }
  const double px_per_unit = options.dpi / kMetresPerInch;
  // Checked before rendering: Render allocates the whole image (a typo asked for petabytes).
  const cv::Size2d size = RenderedSize(board, px_per_unit);
  if (!(size.width <= kMaxBoardImageSide && size.height <= kMaxBoardImageSide)) {
    std::ostringstream what;
    what << std::setprecision(15) << "--dpi " << options.dpi << " with ";
    if (board.is_chessboard()) {
      what << "--square " << board.unit_size();
    } else {
      what << options.aprilgrid.string() << " (" << board.Describe() << ")";
    }
    what << ": the board image would be " << std::round(size.width) << "x" << std::round(size.height)
         << " px, more than " << kMaxBoardImageSide << " a side; are the sizes in metres?";
    throw std::invalid_argument(what.str());
  }
  const cv::Mat image = board.Render(px_per_unit);
  WriteImage(options.out / "board.png", image);
  board.WriteYaml(options.out / "board.yaml");
  out << "wrote " << (options.out / "board.png").string() << " (" << image.cols << "x" << image.rows
      << " px, print at " << options.dpi << " dpi = "
      << image.cols / options.dpi * 25.4 << " x " << image.rows / options.dpi * 25.4
      << " mm, 100% scale) and " << (options.out / "board.yaml").string() << "\n"
      << "measure the printed " << (board.is_chessboard() ? "square" : "tag black border")
      << " and put the measured length in board.yaml (or --square) before calibrating\n";
  return 0;
}

}  // namespace

calibration::CalibrationBoard BoardFromOptions(const CalibrateOptions& options) {
  const bool chess = !options.chessboard.empty();
  const bool grid = !options.aprilgrid.empty();
  if (chess == grid) {
    throw std::invalid_argument("give exactly one board: --chessboard COLSxROWS --square SIZE, or --aprilgrid BOARD.yaml");
  }
  if (grid) return calibration::CalibrationBoard::ReadYaml(options.aprilgrid);
  std::smatch match;
  static const std::regex kShape(R"((\d+)[xX](\d+))");
  if (!std::regex_match(options.chessboard, match, kShape)) {
    throw std::invalid_argument("--chessboard: '" + options.chessboard +
                                "' is not COLSxROWS (inner corners, e.g. 9x6)");
  }
  // Parsed here, not by std::stoi, so that a count past int names the option too.
  const auto corners = [&](const std::string& digits, const char* what) {
    int count = 0;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), count);
    if (error != std::errc() || end != digits.data() + digits.size() || count < kMinChessboardCorners ||
        count > kMaxChessboardCorners) {
      throw std::invalid_argument("--chessboard: '" + options.chessboard + "': " + digits + " inner corners " +
                                  what + " is not in " + std::to_string(kMinChessboardCorners) + ".." +
                                  std::to_string(kMaxChessboardCorners));
    }
    return count;
  };
  const int cols = corners(match[1], "across");
  const int rows = corners(match[2], "down");
  if (!(options.square > 0 && std::isfinite(options.square))) {
    throw std::invalid_argument("--square: the chessboard needs a positive square size (got " +
                                std::to_string(options.square) + ")");
  }
  try {
    return calibration::CalibrationBoard(calibration::ChessboardSpec{cols, rows, options.square});
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--chessboard ") + options.chessboard + ": " + e.what());
  }
}

std::vector<std::filesystem::path> ExpandGlob(const std::string& pattern, const std::string& option) {
  glob_t matches{};
  const int status = ::glob(pattern.c_str(), GLOB_ERR, nullptr, &matches);
  std::vector<std::filesystem::path> paths;
  for (std::size_t i = 0; status == 0 && i < matches.gl_pathc; ++i) paths.emplace_back(matches.gl_pathv[i]);
  ::globfree(&matches);
  if (status == GLOB_NOMATCH || (status == 0 && paths.empty())) {
    throw std::runtime_error(option + " '" + pattern + "': no file matches");
  }
  if (status != 0) throw std::runtime_error(option + " '" + pattern + "': cannot read the directory");
  std::sort(paths.begin(), paths.end());
  return paths;
}

// A real rig's cameras are further apart than 1/25 of a board square (1 mm for 25 mm squares).
constexpr double kMinBaselineUnits = 0.04;

int RunCalibrate(const CalibrateOptions& options, std::ostream& out) {
  const calibration::CalibrationBoard board = BoardFromOptions(options);
  if (options.out.empty()) throw std::invalid_argument("--out: an output directory is required");
  if (options.make_board) return MakeBoard(board, options, out);

  if (options.left_glob.empty() || options.right_glob.empty()) {
    throw std::invalid_argument("--left and --right image patterns are required (or --make-board)");
  }
  const auto left = ExpandGlob(options.left_glob, "--left");
  const auto right = ExpandGlob(options.right_glob, "--right");
  if (left.size() != right.size()) {
    throw std::runtime_error("--left '" + options.left_glob + "' matches " + std::to_string(left.size()) +
                             " images but --right '" + options.right_glob + "' matches " +
                             std::to_string(right.size()) + "; pairs need one of each");
  }
  std::vector<calibration::StereoImagePair> pairs;
  for (std::size_t i = 0; i < left.size(); ++i) {
    std::error_code error;
    if (left[i] == right[i] || std::filesystem::equivalent(left[i], right[i], error)) {
      throw std::runtime_error("--left '" + options.left_glob + "' and --right '" + options.right_glob +
                               "': pair " + std::to_string(i + 1) + " is " + left[i].string() +
                               " twice; a stereo pair needs one image from each camera");
    }
    pairs.push_back({left[i], right[i]});
  }

  calibration::ObservationCallback save_corners;
  if (options.save_corners) {
    save_corners = [&](const std::filesystem::path& image_path, const cv::Mat& image,
                       const calibration::BoardObservation& observation) {
      const bool is_left = std::find(left.begin(), left.end(), image_path) != left.end();
      const auto target = options.out / "corners" / (is_left ? "cam0" : "cam1") /
                          (image_path.stem().string() + ".png");
      WriteImage(target, calibration::DrawObservation(board, image, observation));
    };
  }
  calibration::DetectedViews detected;
  {
    ProgressBar bar("finding the board", pairs.size());
    detected = calibration::DetectBoardInPairs(
        board, pairs, [&](std::size_t done, std::size_t) { bar.Update(done); }, save_corners);
  }

  calibration::StereoCalibrationOptions calibration_options;
  calibration_options.min_views = options.min_views;
  calibration_options.rectify_alpha = options.alpha;
  calibration_options.refine_intrinsics = !options.fix_intrinsics;
  const calibration::StereoCalibrationResult result =
      calibration::CalibrateStereo(board, detected, calibration_options);
  // Copies of one camera's images calibrate to cameras at one place, a rig that reading
  // sensor.yaml refuses (no disparity, no depth): refused here, before anything is written.
  const double min_baseline = kMinBaselineUnits * board.unit_size();
  if (!(result.baseline >= min_baseline)) {
    char text[160];
    std::snprintf(text, sizeof text, "baseline %.6g is under %.3g (units of the %s): the two cameras are at one place",
                  result.baseline, min_baseline, board.is_chessboard() ? "square size" : "tag size");
    throw std::runtime_error("--left '" + options.left_glob + "', --right '" + options.right_glob + "': " + text +
                             "; are the left and right images copies of one camera's? Nothing written");
  }
  calibration::WriteCalibrationOutputs(options.out, board, result,
                                       {options.camera_name, options.rate_hz});

  char line[256];
  for (const calibration::StereoViewReport& view : result.views) {
    if (view.used) {
      std::snprintf(line, sizeof line, "  %s | %s: %.3f px (left %.3f, right %.3f)\n",
                    view.files.left.filename().c_str(), view.files.right.filename().c_str(),
                    view.rms_px, view.rms_left_px, view.rms_right_px);
    } else {
      std::snprintf(line, sizeof line, "  %s | %s: dropped, %s\n", view.files.left.filename().c_str(),
                    view.files.right.filename().c_str(), view.drop_reason.c_str());
    }
    out << line;
  }
  std::snprintf(line, sizeof line,
                "%s: %d of %zu pairs used\nstereo RMS %.3f px (each camera alone %.3f / %.3f px), "
                "rectified epipolar error %.3f px, baseline %.4f (units of the %s)\n",
                board.Describe().c_str(), result.views_used, result.views.size(), result.rms_px,
                result.rms_left_mono_px, result.rms_right_mono_px, result.rectified_epipolar_px,
                result.baseline, board.is_chessboard() ? "square size" : "tag size");
  out << line << "wrote " << (options.out / "cam0").string() << "/{sensor,camera_info}.yaml, "
      << (options.out / "cam1").string() << "/{sensor,camera_info}.yaml, "
      << (options.out / "calibration.json").string() << "\n";
  return 0;
}

}  // namespace pointguard::app
