#pragma once
// `pointguard calibrate`: stereo calibration from image pairs, and printable boards.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "pointguard/calibration/board.h"

namespace pointguard::app {

struct CalibrateOptions {
  std::string left_glob, right_glob;  // image patterns; sorted matches are paired
  std::string chessboard;             // "COLSxROWS" inner corners
  double square = 0;                  // chessboard square edge [board unit]
  std::filesystem::path aprilgrid;    // AprilTag grid board file
  std::filesystem::path out;          // output directory
  bool make_board = false;            // write DIR/board.png + DIR/board.yaml instead
  double dpi = 300;                   // --make-board print resolution (board unit = metre)
  bool save_corners = false;          // DIR/corners/cam{0,1}/<image>.png
  int min_views = 6;
  double alpha = 0;                   // rectification: 0 valid pixels only, 1 all pixels
  bool fix_intrinsics = false;        // skip the joint refinement of the intrinsics
  std::string camera_name = "stereo";
  double rate_hz = 0;                 // written to sensor.yaml; 0 = unknown
};

// The board of --chessboard/--square or --aprilgrid; throws naming the option.
calibration::CalibrationBoard BoardFromOptions(const CalibrateOptions& options);

// Files matching a shell pattern (wildcards *, ?, [...] anywhere), sorted by name.
// Throws naming `option` when nothing matches.
std::vector<std::filesystem::path> ExpandGlob(const std::string& pattern, const std::string& option);

// Runs the command; progress on stderr (a bar when it is a terminal), a summary on out.
// Returns the exit code; throws std::runtime_error on bad input.
int RunCalibrate(const CalibrateOptions& options, std::ostream& out);

}  // namespace pointguard::app
