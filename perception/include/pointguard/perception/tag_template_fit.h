#pragma once
// Sub-pixel refinement of a small decoded tag by fitting the image of its whole known pattern.
//
// Why: under about 2 px a tag cell (a tag36h11 under 16 px across) the border edge fit of
// corner_refinement.h has no room: a band that holds a blurred edge reaches the next cells.
// Once a tag is decoded, every one of its cells is known, so the image of the whole bitmap is a
// model with 12 parameters: a plane homography G from undistorted normalised coordinates to
// tag cells (8; exact for a plane under any lens distortion, because the fit runs in undistorted
// coordinates), the dark level, the contrast, the brightness just beyond the bitmap, and the
// blur. Every pixel inside the bitmap constrains it (about 150 at 11 px across), through every
// cell edge and not only the four outer ones:
//   I(x) = dark + contrast * (W(G x) + beyond * O(G x))
// W is the blurred sum of the white cells' indicators and O the blurred outside of the bitmap;
// a cell's blurred indicator is a product of two blurred steps per axis, a step being the
// logistic S(1.702 t / sigma) (within 1 % of the Gaussian's), sigma the blur in cells (optics
// and pixel area together). Gauss-Newton with Levenberg's damping; pixel centres are at
// integer coordinates (OpenCV's convention).
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pointguard/perception/corner_refinement.h"

namespace pointguard::perception {

struct TagTemplateSettings {
  bool enabled = true;
  double max_cell_px = 2.5;     // tags with larger cells are refined by their edges [px a cell]
  double min_cell_px = 0.8;     // smaller ones cannot be decoded anyway [px a cell]
  double margin_cells = 0.25;   // fitted pixels lie at least this far inside the bitmap [cells]
  // 1: the pixels chosen with the detector's corners are kept (a pixel just outside the bitmap
  // is modelled by `beyond`); more re-select them with the fitted homography and refit.
  int passes = 1;
  int max_iterations = 25;      // per pass
  double max_shift_px = 1.5;    // a corner moving further is rejected as a bad fit [px]
};

// One id's bitmap as white flags, `cells` x `cells` (the whole code image of TagFamily::Bitmap,
// its white outer ring included), with the black border `cells_across_border` wide.
class TagTemplate {
 public:
  TagTemplate(const cv::Mat& bitmap, int cells_across_border);
  int cells() const { return cells_; }
  int cells_across_border() const { return border_; }
  bool white(int row, int col) const { return white_[static_cast<std::size_t>(row * cells_ + col)] != 0; }

 private:
  int cells_ = 0;
  int border_ = 0;
  std::vector<std::uint8_t> white_;
};

// `corners_px` in libapriltag's order (the detection's, which orders them by the decoded
// rotation). Never fails: without a usable fit the detector's corners are returned (undistorted)
// with refined_edges 0; a fit gives refined_edges 4 and edge_rms its residual [grey levels].
RefinedCorners FitTagTemplate(const cv::Mat& grey, UndistortedPixelMap& map, const Corners2d& corners_px,
                              const TagTemplate& tag, const TagTemplateSettings& settings = {});

}  // namespace pointguard::perception
