#pragma once
// Calibration boards: a chessboard (inner corners, square size) or a grid of AprilTags.
// Board frame (OpenCV's): origin at the first inner corner (chessboard) or at the top-left
// tag's top-left border corner (AprilTag grid), x to the right and y down the printed page,
// z into the page. Lengths are in the unit of the board file ("SIZE"): give them in metres
// and every calibrated length is in metres.
//
// Board file (YAML), written beside the printable PNG by `pointguard calibrate --make-board`:
//   board: chessboard            board: aprilgrid
//   cols: 9   # inner corners    tag_family: tag36h11
//   rows: 6                      cols: 6   # tags across
//   square_size: 0.025           rows: 6   # tags down
//                                tag_size: 0.04   # black border edge
//                                spacing: 0.012   # gap between black borders
//                                first_id: 0      # top-left tag; ids run row by row
#include <filesystem>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <opencv2/core.hpp>

namespace pointguard::calibration {

struct ChessboardSpec {
  int cols = 0;              // inner corners across (OpenCV patternSize.width)
  int rows = 0;              // inner corners down
  double square_size = 0;    // edge of one square [board unit]
};

struct AprilGridSpec {
  std::string tag_family = "tag36h11";
  int cols = 0;              // tags across
  int rows = 0;              // tags down
  double tag_size = 0;       // edge of a tag's outer black border [board unit]
  double spacing = 0;        // gap between neighbouring black borders [board unit]
  int first_id = 0;          // id of the top-left tag; ids increase along rows
};

// The board's points in detection order.
// Invariant: points()[i] has z == 0 and is point id i of every BoardObservation.
class CalibrationBoard {
 public:
  // Throw std::invalid_argument naming the field on impossible geometry (non-positive
  // counts or sizes, a square chessboard whose orientation is ambiguous, tag ids beyond the
  // family, gaps narrower than one tag cell).
  explicit CalibrationBoard(const ChessboardSpec& spec);
  explicit CalibrationBoard(const AprilGridSpec& spec);

  // Board file I/O (format above); errors name the file and the field.
  static CalibrationBoard ReadYaml(const std::filesystem::path& path);
  void WriteYaml(const std::filesystem::path& path) const;

  bool is_chessboard() const { return std::holds_alternative<ChessboardSpec>(spec_); }
  const std::variant<ChessboardSpec, AprilGridSpec>& spec() const { return spec_; }
  const std::vector<cv::Point3f>& points() const { return points_; }
  // The unit lengths are quoted in: the square size, or the tag size [board unit].
  double unit_size() const;
  // "chessboard 9x6, square 0.025" / "aprilgrid tag36h11 6x6, tag 0.04, spacing 0.012".
  std::string Describe() const;

  // The printable image (CV_8UC1, a white quiet zone of one square or one spacing around) at
  // `px_per_unit` pixels per board unit.
  cv::Mat Render(double px_per_unit) const;
  // Where board point p lands in Render(px_per_unit), in OpenCV pixel coordinates (pixel
  // centres at integers).
  cv::Point2d RenderedPixel(const cv::Point3f& p_board, double px_per_unit) const;

 private:
  std::variant<ChessboardSpec, AprilGridSpec> spec_;
  std::vector<cv::Point3f> points_;
};

// The board as seen in one image.
// Invariant: point_ids.size() == corners_px.size(); ids are distinct and index
// CalibrationBoard::points(). An empty observation means the board was not found.
struct BoardObservation {
  std::vector<int> point_ids;
  std::vector<cv::Point2f> corners_px;  // subpixel corners [px]
  bool found() const { return !point_ids.empty(); }
};

class AprilTagDetector;

// Finds the board in grey images. Owns an AprilTag detector for AprilTag boards, so one
// BoardDetector per thread. Keeps a reference to the board, which must outlive it.
class BoardDetector {
 public:
  explicit BoardDetector(const CalibrationBoard& board);
  ~BoardDetector();
  BoardDetector(const BoardDetector&) = delete;
  BoardDetector& operator=(const BoardDetector&) = delete;

  // Chessboards: every inner corner or nothing. AprilTag grids: the corners of every
  // decoded tag of the board (hamming <= 1), or nothing when fewer than kMinTags are seen.
  BoardObservation Detect(const cv::Mat& grey);
  static constexpr int kMinTags = 4;

 private:
  const CalibrationBoard& board_;
  std::unique_ptr<AprilTagDetector> tag_detector_;
};

// Draws an observation onto a copy of `image` (for --save-corners).
cv::Mat DrawObservation(const CalibrationBoard& board, const cv::Mat& image,
                        const BoardObservation& observation);

}  // namespace pointguard::calibration
