#pragma once
// `pointguard track --dataset DIR --out DIR`: perception alone over a recorded dataset.
//   OUT/targets.csv   "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]" (the ground-truth
//                     columns), one row per target per frame in which it is tracked or coasting
//   OUT/targets_state.csv  "#timestamp [ns],id,state,predicted,position_sigma [m]": one row per
//                     row of targets.csv, in its order: tracking|coasting, 1 when the row is
//                     a prediction (the target unseen in that frame), and sqrt of the trace of
//                     its position covariance
//   OUT/summary.json  frames, detection rate per target, errors against the ground truth when
//                     the dataset has it, processing time per frame
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/target_perception.h"

namespace pointguard::perception {

struct TrackOptions {
  std::filesystem::path dataset;
  std::filesystem::path out;
  TargetPerceptionSettings settings;
};

// Per target. Invariant: detection_rate = triangulated_visible / fully_visible (fully visible:
// all four corners seen unoccluded by both cameras according to targets0/corners.csv; every
// frame when the dataset has no corner truth); the error statistics rmse_m, p95_m and
// rmse_depth_ratio are over the rows of targets.csv that have a ground-truth row at the same
// timestamp and whose target was sighted in that frame (the filtered measurement: the
// accuracy of the perception); the rows written while the target was unseen (coasting on the
// constant-velocity prediction, e.g. behind the robot's hand) are judged apart, in
// coasting_rmse_m: their error is how far the target moved unpredictably, not a measurement's.
struct TargetTrackSummary {
  int id = 0;
  datasets::Hand hand = datasets::Hand::kRight;
  std::size_t fully_visible = 0;         // frames
  std::size_t triangulated_visible = 0;  // of those, frames with a triangulated sighting
  std::size_t triangulated = 0;          // all frames with a triangulated sighting
  std::size_t one_eye_only = 0;          // frames where only one eye decoded the id
  std::size_t rejected = 0;              // frames where both eyes saw it but the checks failed
  std::size_t rows = 0;                  // rows written to targets.csv
  std::size_t lost_frames = 0;           // frames in state lost
  double detection_rate = 0;
  std::size_t coasting_rows = 0;         // of those, rows while the target was unseen
  std::optional<double> rmse_m, p95_m;      // tracker output vs ground truth, sighted rows [m]
  std::optional<double> rmse_depth_ratio;   // rms of |error| / true depth (C0 z), sighted rows
  std::optional<double> coasting_rmse_m;    // tracker output vs ground truth, unseen rows [m]
  std::optional<double> coasting_max_error_m;  // the worst of those [m]
  std::size_t unflagged_far_rows = 0;  // sighted (not predicted) rows more than 5 cm off
  std::optional<double> sighting_rmse_m;    // raw triangulated sightings vs ground truth [m]
  std::size_t outliers = 0;  // triangulated sightings more than 5 cm from the ground truth
};

struct TrackSummary {
  std::string dataset;
  std::size_t frames = 0;         // delivered and processed
  std::size_t dropped = 0;        // frames the source could not deliver
  std::size_t out_of_order = 0;   // frames older than their predecessor, ignored
  std::size_t full_frame_searches = 0;
  std::vector<std::string> drop_messages;  // the first few
  std::vector<TargetTrackSummary> targets;
  double decode_ms_median = 0, decode_ms_p99 = 0;        // image reading per frame
  double processing_ms_median = 0, processing_ms_p99 = 0;  // detection + tracking per frame
  double wall_s = 0;              // the whole run
  double dataset_s = 0;           // time spanned by the dataset
  double real_time_factor = 0;    // dataset_s / wall_s
};

nlohmann::json ToJson(const TrackSummary& summary);

// Reads the dataset, runs TargetPerception on every frame and writes OUT. Bad frames are
// reported on `log` and counted; the run continues. Throws std::runtime_error for a dataset
// that cannot be opened (naming the file) or one without targets0/sensor.yaml.
// `progress(done, total)` is called after every frame when given.
TrackSummary RunTrack(const TrackOptions& options, std::ostream& log,
                      const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace pointguard::perception
