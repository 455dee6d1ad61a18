#pragma once
// Detection rate and accuracy per distance band on a dataset with ground truth: TargetPerception
// (what `track` runs) next to plain libapriltag (its own defaults, one quad_decimate for the
// whole image, no windows, no refinement) on the same images. The reference the perception
// is held to at range: a frame counts for libapriltag when both eyes decoded the target id,
// and its error is that of the tag centres' rays triangulated (libapriltag's homography
// centres, undistorted).
#include <cstddef>
#include <filesystem>
#include <ostream>
#include <vector>

#include "pointguard/perception/target_perception.h"

namespace pointguard::perception {

// One target in one band. Rates are over `frames`; rel_rmse are rms of |error| / true depth
// (C0 z) over the frames that method found the target in both eyes (ours: the tracker's
// estimate in frames with a triangulated sighting, as `track`'s rmse_depth_ratio).
struct BandTarget {
  std::size_t frames = 0;             // frames whose truth falls in the band
  std::size_t ours = 0;               // triangulated by TargetPerception
  std::size_t plain_d1 = 0, plain_d2 = 0;  // decoded in both eyes by libapriltag at 1 / 2
  std::size_t ours_where_d1 = 0;      // triangulated by ours among the plain_d1 frames
  double ours_rel_rmse = 0, d1_rel_rmse = 0, d2_rel_rmse = 0;
  double tag_px = 0;                  // mean tag width in cam0 [px] (from the corner truth)
};

// Invariant: targets.size() == the dataset's target count, in targets0 order.
struct DistanceBand {
  double depth_m = 0;  // the band's centre [m]; a frame's depth is rounded to the nearest band
  std::vector<BandTarget> targets;
};

struct RangeReport {
  std::vector<DistanceBand> bands;  // by increasing depth
  double band_width_m = 0.25;
};

// Throws std::runtime_error for a dataset without targets0 or ground truth (naming the file).
RangeReport MeasureRange(const std::filesystem::path& dataset, const TargetPerceptionSettings& settings = {},
                         double band_width_m = 0.25);

// A Markdown table: one row per band and target.
void PrintRangeReport(const RangeReport& report, std::ostream& out);

}  // namespace pointguard::perception
