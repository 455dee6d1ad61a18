#include "pointguard/calibration/board.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "support/scratch_dir.h"

namespace pointguard::calibration {
namespace {

using pointguard::testing::ScratchDir;

// Detecting the board in its own printable image must find every point where
// RenderedPixel says it is.
double MaxCornerErrorPx(const CalibrationBoard& board, double px_per_unit, int* found) {
  cv::Mat image = board.Render(px_per_unit);
  // A camera never sees the page edge-on: give the quiet zone a grey surround.
  cv::copyMakeBorder(image, image, 20, 20, 20, 20, cv::BORDER_CONSTANT, cv::Scalar(120));
  BoardDetector detector(board);
  const BoardObservation observation = detector.Detect(image);
  *found = static_cast<int>(observation.point_ids.size());
  double worst = 0;
  for (std::size_t i = 0; i < observation.point_ids.size(); ++i) {
    const cv::Point2d expected =
        board.RenderedPixel(board.points()[static_cast<std::size_t>(observation.point_ids[i])],
                            px_per_unit) + cv::Point2d(20, 20);
    worst = std::max(worst, cv::norm(cv::Point2d(observation.corners_px[i]) - expected));
  }
  return worst;
}

TEST(CalibrationBoard, ChessboardPointsAreRowMajorInnerCorners) {
  const CalibrationBoard board(ChessboardSpec{9, 6, 0.025});
  ASSERT_EQ(board.points().size(), 54u);
  EXPECT_FLOAT_EQ(board.points()[1].x, 0.025f);
  EXPECT_FLOAT_EQ(board.points()[9].y, 0.025f) << "point 9 starts the second row";
  EXPECT_EQ(board.unit_size(), 0.025);
}

TEST(CalibrationBoard, ChessboardIsFoundWhereItWasDrawn) {
  const CalibrationBoard board(ChessboardSpec{9, 6, 1.0});
  int found = 0;
  const double error = MaxCornerErrorPx(board, 40, &found);
  EXPECT_EQ(found, 54);
  EXPECT_LT(error, 0.05) << "subpixel corners of a perfect image must be exact";
}

TEST(CalibrationBoard, AprilGridIsFoundWhereItWasDrawn) {
  const CalibrationBoard board(AprilGridSpec{"tag36h11", 4, 3, 0.04, 0.012, 10});
  ASSERT_EQ(board.points().size(), 48u);
  int found = 0;
  const double error = MaxCornerErrorPx(board, 1000, &found);  // 40 px per tag, 5 per cell
  EXPECT_EQ(found, 48) << "every corner of the 12 tags";
  EXPECT_LT(error, 0.2) << "tag corners must be where the board put them, in winding order";
}

TEST(CalibrationBoard, YamlRoundTripKeepsTheGeometry) {
  ScratchDir dir;
  const CalibrationBoard grid(AprilGridSpec{"tag25h9", 5, 4, 0.05, 0.015, 3});
  grid.WriteYaml(dir / "grid.yaml");
  const CalibrationBoard grid_read = CalibrationBoard::ReadYaml(dir / "grid.yaml");
  EXPECT_EQ(grid_read.Describe(), grid.Describe());
  EXPECT_EQ(grid_read.points(), grid.points());
  const CalibrationBoard chess(ChessboardSpec{7, 5, 0.03});
  chess.WriteYaml(dir / "chess.yaml");
  EXPECT_EQ(CalibrationBoard::ReadYaml(dir / "chess.yaml").points(), chess.points());
}

TEST(CalibrationBoard, ImpossibleBoardsAreRejectedByField) {
  EXPECT_THROW(CalibrationBoard(ChessboardSpec{6, 6, 1.0}), std::invalid_argument)
      << "a square chessboard's corner order is ambiguous";
  EXPECT_THROW(CalibrationBoard(ChessboardSpec{9, 6, 0.0}), std::invalid_argument);
  EXPECT_THROW(CalibrationBoard(AprilGridSpec{"tag36h11", 6, 6, 0.04, 0.005, 0}), std::invalid_argument)
      << "a gap of less than two cells leaves no white ring between tags";
  EXPECT_THROW(CalibrationBoard(AprilGridSpec{"tag36h11", 30, 20, 0.04, 0.01, 0}), std::invalid_argument)
      << "600 tags exceed tag36h11's 587 ids";
  ScratchDir dir;
  const auto path = dir.Write("board.yaml", "board: aprilgrid\ntag_family: tag36h11\ncols: 6\nrows: 6\n"
                                            "tag_size: 0.04\nspacing: 0.001\n");
  try {
    CalibrationBoard::ReadYaml(path);
    ADD_FAILURE() << "a too narrow spacing must be rejected";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": spacing: 0.001"), std::string::npos)
        << e.what();
  }
  const auto missing = dir.Write("missing.yaml", "board: chessboard\ncols: 9\nsquare_size: 1\n");
  EXPECT_THROW(CalibrationBoard::ReadYaml(missing), std::runtime_error);
}

// cols * rows overflowed int: 70000x70000 was reported as "0 + 605032704 tags".
TEST(CalibrationBoard, TagCountPastIntIsReportedAsItIs) {
  ScratchDir dir;
  const auto path = dir.Write("board.yaml", "board: aprilgrid\ntag_family: tag36h11\ncols: 70000\n"
                                            "rows: 70000\ntag_size: 0.04\nspacing: 0.012\n");
  try {
    CalibrationBoard::ReadYaml(path);
    ADD_FAILURE() << "70000x70000 tags must be rejected";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() +
                                         ": first_id: 0 + 4900000000 tags exceeds the 587 ids of tag36h11"),
              std::string::npos)
        << e.what();
  }
  // 4 * 1073741849 wrapped to 100 tags, which passed, and its points exhausted memory.
  EXPECT_THROW(CalibrationBoard(AprilGridSpec{"tag36h11", 4, 1073741849, 0.04, 0.012, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace pointguard::calibration
