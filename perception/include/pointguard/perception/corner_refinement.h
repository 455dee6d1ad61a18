#pragma once
// Sub-pixel refinement of a detected tag's outer corners by fitting each edge of the black
// border as a blurred straight step, in undistorted coordinates.
//
// Why: libapriltag's corners come from a line fit on (decimated) segment boundaries and are
// biased by a fraction of a pixel; triangulation turns that bias into depth error. Here each
// pixel in a band around an edge is mapped to undistorted normalised coordinates (where the
// edge is straight even under strong radial distortion) and the edge is fitted as
//   I(x) = dark + (light - dark) * S((n . x - rho) * f / s)
// (S the logistic step, s the blur scale in pixels) by Levenberg-Marquardt over (angle, rho,
// dark, light, s). A symmetric blur moves no edge, so the corners (intersections of adjacent
// edges) are unbiased. Pixel centres are at integer coordinates (OpenCV's convention).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/perception/tag_pose.h"

namespace pointguard::perception {

struct CornerRefinementSettings {
  bool enabled = true;
  int passes = 2;                   // re-select the band around the refined edges and refit
  double band_fraction = 0.6;       // half-width of the band as a fraction of one tag cell
  double max_half_width_px = 4.0;   // band half-width cap [px]
  double min_half_width_px = 1.0;   // smaller bands (tiny tags) keep the detector's corners
  double max_shift_px = 2.0;        // a corner moving further is rejected as a bad fit [px]
  int max_samples_per_edge = 320;   // larger bands are thinned evenly (speed on near tags)
};

// Invariant: xy[k] = camera.PixelToNormalized(px[k]) for every corner; refined_edges counts
// the edges fitted (0..4; an edge that could not be fitted keeps the detector's line).
struct RefinedCorners {
  Corners2d xy{};   // undistorted normalised coordinates
  Corners2d px{};   // distorted pixels
  int refined_edges = 0;
  double edge_rms = 0;  // rms residual of the edge fits [grey levels]
};

// The undistorted normalised coordinates of every pixel centre of one camera, computed in
// 16x16 tiles the first time a tile is asked for. Why: the refinement maps each band pixel
// to undistorted coordinates, and CameraModel's iterative undistortion costs ~150 ns a pixel,
// half of the refinement's time; a tracked tag's bands touch the same few tiles frame after
// frame. Stored as float (1e-7 normalised, ~5e-5 px: far below corner noise). Not
// thread-safe: one map per camera per thread, like the detectors.
class UndistortedPixelMap {
 public:
  explicit UndistortedPixelMap(const calibration::CameraModel& camera);
  const calibration::CameraModel& camera() const { return camera_; }
  // camera.PixelToNormalized({x, y}) to float precision; 0 <= x < width_px, 0 <= y < height_px.
  Eigen::Vector2d At(int x, int y) {
    const int tile = (y / kTile) * tiles_x_ + x / kTile;
    if (ready_[static_cast<std::size_t>(tile)] == 0) FillTile(tile);
    const float* xy = &xy_[2 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(camera_.width_px) +
                                 static_cast<std::size_t>(x))];
    return {xy[0], xy[1]};
  }

 private:
  static constexpr int kTile = 16;
  void FillTile(int tile);

  calibration::CameraModel camera_;
  int tiles_x_ = 0;
  std::vector<float> xy_;            // x, y per pixel, row-major
  std::vector<std::uint8_t> ready_;  // per tile: xy_ filled
};

// `corners_px` in libapriltag's order; `cells_across_border` is the family's width_at_border
// (8 for tag36h11). Never fails: without a usable fit the detector's corners are returned
// (undistorted).
RefinedCorners RefineTagCorners(const cv::Mat& grey, const calibration::CameraModel& camera,
                                const Corners2d& corners_px, int cells_across_border,
                                const CornerRefinementSettings& settings = {});
// The same with the camera's undistortion looked up in `map` (the hot path: same result to
// float precision of the band coordinates). `grey` must have the camera's size; another size
// falls back to the direct undistortion.
RefinedCorners RefineTagCorners(const cv::Mat& grey, UndistortedPixelMap& map,
                                const Corners2d& corners_px, int cells_across_border,
                                const CornerRefinementSettings& settings = {});

}  // namespace pointguard::perception
