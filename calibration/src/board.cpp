#include "pointguard/calibration/board.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/calibration/apriltag_detector.h"
#include "pointguard/calibration/apriltag_family.h"
#include "yaml_util.h"

namespace pointguard::calibration {

namespace {

// Tag corner k of libapriltag's winding (apriltag_detection_t::p) in the tag's own printed
// square, x right and y down, in units of the black border: p[0] = (-1, 1) of the tag's
// homography is its bottom-left corner in the image of an upright tag.
const std::array<cv::Point2d, 4> kTagCornerOffsets = {
    cv::Point2d(0, 1), cv::Point2d(1, 1), cv::Point2d(1, 0), cv::Point2d(0, 0)};

void Require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("board: " + field + ": " + what);
}

std::string Format(double value) { return FormatDouble(value); }

// Cells of the tag's white ring on each side of the black border (1 for tag36h11).
int RingCells(const TagFamily& family) {
  return (family.total_width() - family.width_at_border()) / 2;
}

// Quiet zone around the outermost points [board unit], and the board's top-left corner in
// the board frame.
double Margin(const std::variant<ChessboardSpec, AprilGridSpec>& spec) {
  if (const auto* chess = std::get_if<ChessboardSpec>(&spec)) return chess->square_size;
  return std::get<AprilGridSpec>(spec).spacing;
}

cv::Point2d RenderOrigin(const std::variant<ChessboardSpec, AprilGridSpec>& spec) {
  // Board-frame coordinates of the image's top-left edge.
  if (const auto* chess = std::get_if<ChessboardSpec>(&spec)) {
    const double offset = 2 * chess->square_size;  // quiet zone plus the outer square
    return {-offset, -offset};
  }
  const double margin = Margin(spec);
  return {-margin, -margin};
}

}  // namespace

CalibrationBoard::CalibrationBoard(const ChessboardSpec& spec) : spec_(spec) {
  Require(spec.cols >= 2, "cols", std::to_string(spec.cols) + " inner corners, need at least 2");
  Require(spec.rows >= 2, "rows", std::to_string(spec.rows) + " inner corners, need at least 2");
  Require(spec.cols != spec.rows, "cols",
          "a square " + std::to_string(spec.cols) + "x" + std::to_string(spec.rows) +
              " chessboard has no defined orientation; use different inner-corner counts");
  Require(std::isfinite(spec.square_size) && spec.square_size > 0, "square_size",
          Format(spec.square_size) + " is not a positive length");
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      points_.emplace_back(static_cast<float>(col * spec.square_size),
                           static_cast<float>(row * spec.square_size), 0.0f);
    }
  }
}

CalibrationBoard::CalibrationBoard(const AprilGridSpec& spec) : spec_(spec) {
  const TagFamily family(spec.tag_family);  // throws naming an unknown family
  Require(spec.cols >= 1, "cols", std::to_string(spec.cols) + " tags, need at least 1");
  Require(spec.rows >= 1, "rows", std::to_string(spec.rows) + " tags, need at least 1");
  // In 64 bits: a board file's cols * rows (or first_id + that) can pass int.
  const std::int64_t tags = std::int64_t{spec.cols} * spec.rows;
  Require(tags >= BoardDetector::kMinTags, "rows",
          std::to_string(tags) + " tags, need at least " + std::to_string(BoardDetector::kMinTags));
  Require(std::isfinite(spec.tag_size) && spec.tag_size > 0, "tag_size",
          Format(spec.tag_size) + " is not a positive length");
  const double cell = spec.tag_size / family.width_at_border();
  const double min_spacing = 2 * RingCells(family) * cell;
  Require(std::isfinite(spec.spacing) && spec.spacing >= min_spacing * (1 - 1e-9), "spacing",
          Format(spec.spacing) + " leaves no white ring between tags; need at least " +
              Format(min_spacing) + " (" + std::to_string(2 * RingCells(family)) + " cells)");
  Require(spec.first_id >= 0 && spec.first_id + tags <= family.size(), "first_id",
          std::to_string(spec.first_id) + " + " + std::to_string(tags) + " tags exceeds the " +
              std::to_string(family.size()) + " ids of " + spec.tag_family);
  const double pitch = spec.tag_size + spec.spacing;
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      for (const cv::Point2d& corner : kTagCornerOffsets) {
        points_.emplace_back(static_cast<float>(col * pitch + corner.x * spec.tag_size),
                             static_cast<float>(row * pitch + corner.y * spec.tag_size), 0.0f);
      }
    }
  }
}

CalibrationBoard CalibrationBoard::ReadYaml(const std::filesystem::path& path) {
  const YamlFile file(path);
  const YAML::Node& root = file.root();
  const std::string kind = file.String(root, "board");
  try {
    if (kind == "chessboard") {
      return CalibrationBoard(ChessboardSpec{file.Int(root, "cols"), file.Int(root, "rows"),
                                             file.Double(root, "square_size")});
    }
    if (kind == "aprilgrid") {
      AprilGridSpec spec;
      spec.tag_family = file.String(root, "tag_family");
      spec.cols = file.Int(root, "cols");
      spec.rows = file.Int(root, "rows");
      spec.tag_size = file.Double(root, "tag_size");
      spec.spacing = file.Double(root, "spacing");
      if (root["first_id"]) spec.first_id = file.Int(root, "first_id");
      return CalibrationBoard(spec);
    }
  } catch (const std::invalid_argument& e) {
    // "board: spacing: ..." -> "<file>: spacing: ..."
    std::string what = e.what();
    if (what.rfind("board: ", 0) == 0) what.erase(0, 7);
    throw std::runtime_error(path.string() + ": " + what);
  }
  throw file.Error("board", "'" + kind + "', expected 'chessboard' or 'aprilgrid'");
}

void CalibrationBoard::WriteYaml(const std::filesystem::path& path) const {
  std::ostringstream out;
  out << "# pointguard calibration board (lengths in the unit of every calibrated length).\n";
  if (const auto* chess = std::get_if<ChessboardSpec>(&spec_)) {
    out << "board: chessboard\n"
        << "cols: " << chess->cols << "  # inner corners across\n"
        << "rows: " << chess->rows << "  # inner corners down\n"
        << "square_size: " << Format(chess->square_size) << "\n";
  } else {
    const auto& grid = std::get<AprilGridSpec>(spec_);
    out << "board: aprilgrid\n"
        << "tag_family: " << grid.tag_family << "\n"
        << "cols: " << grid.cols << "  # tags across\n"
        << "rows: " << grid.rows << "  # tags down\n"
        << "tag_size: " << Format(grid.tag_size) << "  # edge of the black border\n"
        << "spacing: " << Format(grid.spacing) << "  # gap between neighbouring black borders\n"
        << "first_id: " << grid.first_id << "  # top-left tag; ids increase along rows\n";
  }
  WriteTextFile(path, out.str());
}

double CalibrationBoard::unit_size() const {
  if (const auto* chess = std::get_if<ChessboardSpec>(&spec_)) return chess->square_size;
  return std::get<AprilGridSpec>(spec_).tag_size;
}

std::string CalibrationBoard::Describe() const {
  if (const auto* chess = std::get_if<ChessboardSpec>(&spec_)) {
    return "chessboard " + std::to_string(chess->cols) + "x" + std::to_string(chess->rows) +
           ", square " + Format(chess->square_size);
  }
  const auto& grid = std::get<AprilGridSpec>(spec_);
  return "aprilgrid " + grid.tag_family + " " + std::to_string(grid.cols) + "x" +
         std::to_string(grid.rows) + ", tag " + Format(grid.tag_size) + ", spacing " +
         Format(grid.spacing);
}

cv::Point2d CalibrationBoard::RenderedPixel(const cv::Point3f& p_board, double px_per_unit) const {
  const cv::Point2d origin = RenderOrigin(spec_);
  // Edge coordinates (pixel i spans [i, i + 1)) to OpenCV's centre-at-integer convention.
  return {(p_board.x - origin.x) * px_per_unit - 0.5, (p_board.y - origin.y) * px_per_unit - 0.5};
}

cv::Mat CalibrationBoard::Render(double px_per_unit) const {
  if (!(std::isfinite(px_per_unit) && px_per_unit > 0)) {
    throw std::invalid_argument("board: px_per_unit: " + Format(px_per_unit) + " is not positive");
  }
  const cv::Point2d origin = RenderOrigin(spec_);
  // Each pixel takes the colour of the board at its centre.
  const auto board_x = [&](int col) { return (col + 0.5) / px_per_unit + origin.x; };
  const auto board_y = [&](int row) { return (row + 0.5) / px_per_unit + origin.y; };

  if (const auto* chess = std::get_if<ChessboardSpec>(&spec_)) {
    const double s = chess->square_size;
    const cv::Size size(static_cast<int>(std::lround((chess->cols + 3) * s * px_per_unit)),
                        static_cast<int>(std::lround((chess->rows + 3) * s * px_per_unit)));
    cv::Mat image(size, CV_8UC1, cv::Scalar(255));
    for (int row = 0; row < size.height; ++row) {
      // Square index -1 is the top-left outer square; -2 and cols + 1 are the quiet zone.
      const int sy = static_cast<int>(std::floor(board_y(row) / s));
      if (sy < -1 || sy > chess->rows - 1) continue;
      auto* line = image.ptr<uint8_t>(row);
      for (int col = 0; col < size.width; ++col) {
        const int sx = static_cast<int>(std::floor(board_x(col) / s));
        if (sx < -1 || sx > chess->cols - 1) continue;
        if ((sx + sy) % 2 == 0) line[col] = 0;  // the outer top-left square (-1, -1) is black
      }
    }
    return image;
  }

  const auto& grid = std::get<AprilGridSpec>(spec_);
  const TagFamily family(grid.tag_family);
  const double pitch = grid.tag_size + grid.spacing;
  const double cell = grid.tag_size / family.width_at_border();
  const int ring = RingCells(family);
  const double extent_x = grid.cols * pitch - grid.spacing + 2 * Margin(spec_);
  const double extent_y = grid.rows * pitch - grid.spacing + 2 * Margin(spec_);
  const cv::Size size(static_cast<int>(std::lround(extent_x * px_per_unit)),
                      static_cast<int>(std::lround(extent_y * px_per_unit)));
  cv::Mat image(size, CV_8UC1, cv::Scalar(255));
  std::vector<cv::Mat> bitmaps;
  for (int i = 0; i < grid.rows * grid.cols; ++i) bitmaps.push_back(family.Bitmap(grid.first_id + i));
  for (int row = 0; row < size.height; ++row) {
    const double y = board_y(row);
    const int tag_row = static_cast<int>(std::floor(y / pitch));
    if (tag_row < 0 || tag_row >= grid.rows) continue;
    // Cell within the tag's full code image (its white ring starts at -ring cells).
    const int cell_y = static_cast<int>(std::floor((y - tag_row * pitch) / cell)) + ring;
    if (cell_y >= family.total_width()) continue;
    auto* line = image.ptr<uint8_t>(row);
    for (int col = 0; col < size.width; ++col) {
      const double x = board_x(col);
      const int tag_col = static_cast<int>(std::floor(x / pitch));
      if (tag_col < 0 || tag_col >= grid.cols) continue;
      const int cell_x = static_cast<int>(std::floor((x - tag_col * pitch) / cell)) + ring;
      if (cell_x >= family.total_width()) continue;
      line[col] = bitmaps[static_cast<std::size_t>(tag_row * grid.cols + tag_col)].at<uint8_t>(cell_y, cell_x);
    }
  }
  return image;
}

BoardDetector::BoardDetector(const CalibrationBoard& board) : board_(board) {
  if (const auto* grid = std::get_if<AprilGridSpec>(&board.spec())) {
    AprilTagDetectorSettings settings;
    settings.family = grid->tag_family;
    settings.quad_decimate = 1.0f;  // full resolution: calibration wants every corner exact
    settings.max_hamming = 1;
    tag_detector_ = std::make_unique<AprilTagDetector>(settings);
  }
}

BoardDetector::~BoardDetector() = default;

BoardObservation BoardDetector::Detect(const cv::Mat& grey) {
  BoardObservation observation;
  if (grey.empty() || grey.type() != CV_8UC1) return observation;

  if (const auto* chess = std::get_if<ChessboardSpec>(&board_.spec())) {
    const cv::Size pattern(chess->cols, chess->rows);
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(grey, pattern, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      return observation;
    }
    // Search window: as large as OpenCV's sample (11) but never reaching the next corner.
    double spacing_px = 1e9;
    for (int row = 0; row < chess->rows; ++row) {
      for (int col = 0; col + 1 < chess->cols; ++col) {
        const int i = row * chess->cols + col;
        spacing_px = std::min(spacing_px, cv::norm(corners[static_cast<std::size_t>(i + 1)] -
                                                   corners[static_cast<std::size_t>(i)]));
      }
    }
    const int half_window = std::clamp(static_cast<int>(spacing_px * 0.4), 3, 11);
    cv::cornerSubPix(grey, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-3));
    observation.corners_px = std::move(corners);
    for (int i = 0; i < static_cast<int>(observation.corners_px.size()); ++i) {
      observation.point_ids.push_back(i);
    }
    return observation;
  }

  const auto& grid = std::get<AprilGridSpec>(board_.spec());
  const int tag_count = grid.rows * grid.cols;
  std::map<int, std::vector<const TagDetection*>> by_tag;  // ordered: deterministic output
  const std::vector<TagDetection> detections = tag_detector_->Detect(grey);
  for (const TagDetection& detection : detections) {
    const int tag = detection.id - grid.first_id;
    if (tag < 0 || tag >= tag_count || detection.hamming > 1) continue;
    by_tag[tag].push_back(&detection);
  }
  int tags_used = 0;
  for (const auto& [tag, seen] : by_tag) {
    if (seen.size() != 1) continue;  // an id seen twice cannot be this board's tag
    ++tags_used;
    // Corners are already subpixel: refine_edges fits lines to whole tag edges, which beats
    // cornerSubPix's small window on a synthetic-truth test (RMS 0.09 vs 0.24 px).
    // libapriltag puts pixel centres at half-integers; OpenCV (and the camera model) at integers.
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d& corner = seen.front()->corners_px[k];
      observation.point_ids.push_back(4 * tag + static_cast<int>(k));
      observation.corners_px.emplace_back(static_cast<float>(corner.x() - 0.5),
                                          static_cast<float>(corner.y() - 0.5));
    }
  }
  if (tags_used < kMinTags) return {};
  return observation;
}

cv::Mat DrawObservation(const CalibrationBoard& board, const cv::Mat& image,
                        const BoardObservation& observation) {
  cv::Mat canvas;
  if (image.channels() == 1) {
    cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  } else {
    canvas = image.clone();
  }
  if (const auto* chess = std::get_if<ChessboardSpec>(&board.spec())) {
    cv::drawChessboardCorners(canvas, cv::Size(chess->cols, chess->rows), observation.corners_px,
                              observation.found());
    return canvas;
  }
  const int first_id = std::get<AprilGridSpec>(board.spec()).first_id;
  for (std::size_t i = 0; i < observation.corners_px.size(); ++i) {
    const int k = observation.point_ids[i] % 4;
    const cv::Scalar colour = k == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0);
    cv::circle(canvas, observation.corners_px[i], 3, colour, 1, cv::LINE_AA);
    if (k == 3) {
      cv::putText(canvas, std::to_string(first_id + observation.point_ids[i] / 4), observation.corners_px[i],
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 0, 0), 1, cv::LINE_AA);
    }
  }
  return canvas;
}

}  // namespace pointguard::calibration
