// `pointguard calibrate`: stereo calibration from chessboard or AprilTag-grid image pairs.
#include <iostream>
#include <memory>

#include "pointguard/app/calibrate/calibrate.h"
#include "pointguard/app/command.h"

namespace {

const bool kCalibrateRegistered = pointguard::app::RegisterCommand(
    "calibrate", "stereo calibration from image pairs of a chessboard or AprilTag grid",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<pointguard::app::CalibrateOptions>();
      cmd.footer(
          "Examples:\n"
          "  pointguard calibrate --make-board --chessboard 9x6 --square 0.025 --out board\n"
          "  pointguard calibrate --left 'pairs/left*.png' --right 'pairs/right*.png' \\\n"
          "      --chessboard 9x6 --square 0.025 --out calib\n"
          "Outputs in --out: cam0/sensor.yaml, cam1/sensor.yaml (EuRoC, B = cam0),\n"
          "cam0/camera_info.yaml, cam1/camera_info.yaml (ROS), calibration.json.");
      cmd.add_option("--left", opts->left_glob, "left images, a quoted pattern ('left/*.png')");
      cmd.add_option("--right", opts->right_glob,
                     "right images; the sorted matches of both patterns are paired in order");
      auto* chess = cmd.add_option("--chessboard", opts->chessboard,
                                   "chessboard inner corners COLSxROWS (2..100 each), e.g. 9x6");
      cmd.add_option("--square", opts->square,
                     "chessboard square edge; every output length is in this unit (use metres)");
      auto* grid = cmd.add_option("--aprilgrid", opts->aprilgrid,
                                  "AprilTag grid board file (tag_family, cols, rows, tag_size, spacing)");
      chess->excludes(grid);
      cmd.add_option("--out", opts->out, "output directory")->required();
      cmd.add_flag("--make-board", opts->make_board,
                   "write a printable board.png and its board.yaml into --out instead");
      cmd.add_option("--dpi", opts->dpi, "--make-board print resolution (lengths in metres)")
          ->capture_default_str();
      cmd.add_flag("--save-corners", opts->save_corners,
                   "save every image with its detected corners in --out/corners/cam0|cam1");
      cmd.add_option("--min-views", opts->min_views, "fewest usable pairs accepted")
          ->capture_default_str();
      cmd.add_option("--alpha", opts->alpha,
                     "rectification: 0 keeps valid pixels only, 1 keeps every source pixel")
          ->capture_default_str();
      cmd.add_flag("--fix-intrinsics", opts->fix_intrinsics,
                   "keep each camera's own intrinsics in the stereo step (no joint refinement)");
      cmd.add_option("--camera-name", opts->camera_name,
                     "camera_info names are NAME/left and NAME/right")
          ->capture_default_str();
      cmd.add_option("--rate-hz", opts->rate_hz, "frame rate written to sensor.yaml (0 = unknown)")
          ->capture_default_str();
      return [opts] { return pointguard::app::RunCalibrate(*opts, std::cout); };
    });

}  // namespace
