#include "pointguard/perception/target_perception.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pointguard::perception {
namespace {

// libapriltag thresholds in 4x4-pixel tiles of the decimated image: windows aligned to them
// see the same quads as a search of the whole image at that decimation.
int TileAlignment(float quad_decimate) {
  return std::max(4, static_cast<int>(std::lround(4 * std::max(1.0f, quad_decimate))));
}

}  // namespace

void ValidateTargetPerceptionSettings(const TargetPerceptionSettings& s) {
  ValidateStereoTagDetectorSettings(s.detection);
  ValidateTrackerSettings(s.tracking);
  if (s.full_frame_every < 1) {
    throw std::invalid_argument("perception: full_frame_every: " +
                                std::to_string(s.full_frame_every) + " must be >= 1");
  }
  if (!(s.min_cell_px_decimated > 0)) {
    throw std::invalid_argument("perception: min_cell_px_decimated: " +
                                std::to_string(s.min_cell_px_decimated) + " must be > 0");
  }
  // Windows are searched at up to this decimation, which the detector bounds as its own.
  if (s.max_roi_decimate < 1 || s.max_roi_decimate > calibration::kMaxQuadDecimate) {
    throw std::invalid_argument("perception: max_roi_decimate: " +
                                std::to_string(s.max_roi_decimate) + " must be in 1.." +
                                std::to_string(static_cast<int>(calibration::kMaxQuadDecimate)));
  }
  if (s.fine_search_bands < 0 || s.fine_search_bands > 64) {
    throw std::invalid_argument("perception: fine_search_bands: " + std::to_string(s.fine_search_bands) +
                                " must be in 0..64");
  }
  if (s.fine_band_overlap_px < 0) {
    throw std::invalid_argument("perception: fine_band_overlap_px: " +
                                std::to_string(s.fine_band_overlap_px) + " must be >= 0");
  }
  if (!(s.roi_margin_px >= 0)) {
    throw std::invalid_argument("perception: roi_margin_px: " + std::to_string(s.roi_margin_px) +
                                " must be >= 0");
  }
}

TargetPerception::TargetPerception(const calibration::StereoRig& rig,
                                   const datasets::TargetsDescription& targets,
                                   const TargetPerceptionSettings& settings)
    : settings_(settings),
      detector_(rig, targets, settings.detection),
      tracker_(targets, settings.tracking),
      R_BT_(targets.targets.size(), Eigen::Matrix3d::Identity()) {
  ValidateTargetPerceptionSettings(settings_);
  last_.targets.resize(tracker_.size());
}

std::optional<SearchWindow> TargetPerception::CardWindow(std::size_t i, int eye,
                                                        const TrackedTarget& target) const {
  const calibration::StereoRig& rig = detector_.rig();
  const double card_cells = detector_.cells_total() + 2.0;  // the tag and its white margin
  const double card_half_m =
      0.5 * detector_.targets().tag_size_m * card_cells / detector_.cells_across_border();
  const double sigma_m = std::sqrt(std::max(0.0, target.covariance_p_BT.trace()));
  const calibration::CameraModel& camera = eye == 0 ? rig.cam0 : rig.cam1;
  const Eigen::Isometry3d X_CB = (eye == 0 ? rig.X_BC0 : rig.X_BC1).inverse();
  // The card's corners, in order around it.
  std::array<Eigen::Vector2d, 4> uv;
  const double corner_signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p_BK =
        target.p_BT + R_BT_[i] * Eigen::Vector3d(corner_signs[k][0] * card_half_m,
                                                 corner_signs[k][1] * card_half_m, 0);
    const auto projected = camera.Project(X_CB * p_BK);
    if (!projected) return std::nullopt;  // part of the card behind the camera
    uv[static_cast<std::size_t>(k)] = *projected;
  }
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9, shortest_side_px = 1e9;
  for (std::size_t k = 0; k < 4; ++k) {
    u0 = std::min(u0, uv[k].x());
    u1 = std::max(u1, uv[k].x());
    v0 = std::min(v0, uv[k].y());
    v1 = std::max(v1, uv[k].y());
    shortest_side_px = std::min(shortest_side_px, (uv[(k + 1) % 4] - uv[k]).norm());
  }
  // The coarsest decimation that keeps min_cell_px_decimated per (foreshortened) cell, down
  // to full resolution: a decimation of 2 loses tags under about 29 px.
  const double cell_px = shortest_side_px / card_cells;
  const float decimate = static_cast<float>(std::clamp(
      std::floor(cell_px / settings_.min_cell_px_decimated), 1.0, static_cast<double>(settings_.max_roi_decimate)));
  const int align = TileAlignment(decimate);
  const double depth = std::max(0.05, (X_CB * target.p_BT).z());
  // 3 sigma of the prediction, capped at half the card's image size: the loose
  // constant-velocity model would otherwise grow windows past the whole image, and a
  // target the window misses is searched in the full frame once it coasts.
  const double card_px = std::max(u1 - u0, v1 - v0);
  const double pad = settings_.roi_margin_px + std::min(3 * sigma_m * camera.fu / depth, 0.5 * card_px);
  const int x0 = static_cast<int>(std::floor((u0 - pad) / align)) * align;
  const int y0 = static_cast<int>(std::floor((v0 - pad) / align)) * align;
  const int x1 = static_cast<int>(std::ceil((u1 + pad) / align)) * align;
  const int y1 = static_cast<int>(std::ceil((v1 + pad) / align)) * align;
  const cv::Rect window =
      cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, camera.width_px, camera.height_px);
  if (window.area() <= 0) return std::nullopt;
  return SearchWindow{window, decimate};
}

bool TargetPerception::PlanWindows(std::int64_t t_ns) {
  for (auto& w : last_.windows) w.clear();
  bool full = !settings_.roi_tracking || frames_ % static_cast<std::size_t>(settings_.full_frame_every) == 0;
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    // Where the filter expects the target, even where it is no longer trusted to be handed on.
    const TrackedTarget target = PredictTrackForSearch(tracker_.tracks()[i], settings_.tracking, t_ns);
    if (target.state == TrackState::kLost || target.age_s > settings_.tracking.coast_after_s) {
      full = true;
      continue;
    }
    for (int eye = 0; eye < 2; ++eye) {
      const std::optional<SearchWindow> window = CardWindow(i, eye, target);
      if (window) {
        last_.windows[static_cast<std::size_t>(eye)].push_back(*window);
      } else {
        full = true;  // search everything
      }
    }
  }
  // An eye with no window would search its whole image: that is a full frame anyway.
  if (last_.windows[0].empty() || last_.windows[1].empty()) full = true;
  if (full) {
    // The coarse whole-image search finds the near tags; the small ones keep their windows.
    const float coarse = settings_.detection.detector.quad_decimate;
    for (auto& windows : last_.windows) {
      std::erase_if(windows, [&](const SearchWindow& w) { return w.quad_decimate >= coarse; });
    }
  }
  return !full;
}

void TargetPerception::EpipolarSearch(const datasets::StereoFrame& frame) {
  const calibration::StereoRig& rig = detector_.rig();
  const StereoTagDetectorSettings& d = settings_.detection;
  std::array<std::vector<SearchWindow>, 2> windows;
  for (const TagSighting& s : last_.detection.sightings) {
    if (s.seen[0] == s.seen[1]) continue;
    const int from = s.seen[0] ? 0 : 1;
    const int to = 1 - from;
    const calibration::CameraModel& cam_from = from == 0 ? rig.cam0 : rig.cam1;
    const calibration::CameraModel& cam_to = to == 0 ? rig.cam0 : rig.cam1;
    const Eigen::Isometry3d X_ToFrom = (to == 0 ? rig.X_BC0 : rig.X_BC1).inverse() *
                                       (from == 0 ? rig.X_BC0 : rig.X_BC1);
    const Corners2d& px = s.corners_px[static_cast<std::size_t>(from)];
    double longest_px = 0;
    for (std::size_t k = 0; k < 4; ++k) longest_px = std::max(longest_px, (px[(k + 1) % 4] - px[k]).norm());
    if (!(longest_px > 1)) continue;
    // The tag's apparent size bounds its depth: its least foreshortened side is within a
    // factor of the tilt's cosine and the lens's scale of f * size / depth.
    const double depth = std::sqrt(cam_from.fu * cam_from.fv) * detector_.targets().tag_size_m / longest_px;
    const double near_m = std::max(d.min_depth_m, 0.6 * depth), far_m = std::min(d.max_depth_m, 1.6 * depth);
    if (!(far_m > near_m)) continue;
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    bool projected_all = true;
    for (const Eigen::Vector2d& corner : px) {
      const Eigen::Vector2d xy = cam_from.PixelToNormalized(corner);
      for (const double z : {near_m, far_m}) {
        const auto uv = cam_to.Project(X_ToFrom * Eigen::Vector3d(z * xy.homogeneous()));
        if (!uv) {
          projected_all = false;
          continue;
        }
        u0 = std::min(u0, uv->x());
        u1 = std::max(u1, uv->x());
        v0 = std::min(v0, uv->y());
        v1 = std::max(v1, uv->y());
      }
    }
    if (!projected_all) continue;
    const double pad = 0.5 * longest_px + settings_.roi_margin_px;
    const int align = TileAlignment(1.0f);
    const int x0 = static_cast<int>(std::floor((u0 - pad) / align)) * align;
    const int y0 = static_cast<int>(std::floor((v0 - pad) / align)) * align;
    const int x1 = static_cast<int>(std::ceil((u1 + pad) / align)) * align;
    const int y1 = static_cast<int>(std::ceil((v1 + pad) / align)) * align;
    const cv::Rect window =
        cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, cam_to.width_px, cam_to.height_px);
    if (window.area() > 0) windows[static_cast<std::size_t>(to)].push_back({window, 1.0f});
  }
  detector_.Extend(frame, {std::span<const SearchWindow>(windows[0]), std::span<const SearchWindow>(windows[1])},
                   last_.detection);
  for (std::size_t e = 0; e < 2; ++e) {
    last_.windows[e].insert(last_.windows[e].end(), windows[e].begin(), windows[e].end());
  }
}

void TargetPerception::SearchMissed(const datasets::StereoFrame& frame, bool full) {
  if (settings_.epipolar_search) EpipolarSearch(frame);
  if (!full || settings_.fine_search_bands == 0) return;
  // A target the left eye has not decoded: one band of the left image at full resolution.
  bool missing = false;
  for (const datasets::TargetSpec& target : detector_.targets().targets) {
    const TagSighting* s = last_.detection.Find(target.id);
    if (s == nullptr || !s->seen[0]) missing = true;
  }
  if (!missing) return;
  const int rows = frame.left.rows, cols = frame.left.cols;
  const int bands = settings_.fine_search_bands;
  const int band = static_cast<int>(fine_searches_++ % static_cast<std::size_t>(bands));
  const int align = TileAlignment(1.0f);
  const int half_overlap = settings_.fine_band_overlap_px / 2;
  const int y0 = std::max(0, (band * rows / bands - half_overlap) / align * align);
  const int y1 = std::min(rows, ((band + 1) * rows / bands + half_overlap + align - 1) / align * align);
  const SearchWindow window{cv::Rect(0, y0, cols, y1 - y0), 1.0f};
  detector_.Extend(frame, {std::span<const SearchWindow>(&window, 1), std::span<const SearchWindow>()},
                   last_.detection);
  last_.windows[0].push_back(window);
  if (settings_.epipolar_search) EpipolarSearch(frame);
}

const PerceptionFrame& TargetPerception::Process(const datasets::StereoFrame& frame) {
  if (frames_ > 0 && frame.t_ns <= tracker_.last_update_ns()) {
    last_.update = UpdateStatus::kOutOfOrder;
    last_.detection = StereoDetection{};
    last_.detection.t_ns = frame.t_ns;
    last_.detection.index = frame.index;
    return last_;
  }
  const bool roi = PlanWindows(frame.t_ns);
  const std::array<std::span<const SearchWindow>, 2> planned = {
      std::span<const SearchWindow>(last_.windows[0]), std::span<const SearchWindow>(last_.windows[1])};
  if (roi) {
    last_.detection = detector_.Detect(frame, planned);
  } else {
    last_.detection = detector_.Detect(frame);
    detector_.Extend(frame, planned, last_.detection);
  }
  SearchMissed(frame, !roi);
  last_.update = tracker_.Update(frame.t_ns, last_.detection.sightings);
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const TargetTrack& track = tracker_.tracks()[i];
    if (!track.visible) continue;
    if (const TagSighting* s = last_.detection.Find(track.id)) R_BT_[i] = s->X_BT.linear();
  }
  tracker_.Predict(frame.t_ns, last_.targets);
  ++frames_;
  return last_;
}

}  // namespace pointguard::perception
