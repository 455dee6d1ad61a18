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

bool TargetPerception::PlanWindows(std::int64_t t_ns) {
  for (auto& w : last_.windows) w.clear();
  if (!settings_.roi_tracking || frames_ % static_cast<std::size_t>(settings_.full_frame_every) == 0) {
    return false;
  }
  const calibration::StereoRig& rig = detector_.rig();
  const double card_cells = detector_.cells_total() + 2.0;  // the tag and its white margin
  const double card_half_m =
      0.5 * detector_.targets().tag_size_m * card_cells / detector_.cells_across_border();
  const float default_decimate = settings_.detection.detector.quad_decimate;
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const TrackedTarget target = tracker_.Predict(i, t_ns);
    if (target.state != TrackState::kTracking) return false;
    const double sigma_m = std::sqrt(std::max(0.0, target.covariance_p_BT.trace()));
    for (int eye = 0; eye < 2; ++eye) {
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
        if (!projected) return false;  // part of the card behind the camera: search everything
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
      // The coarsest decimation that keeps min_cell_px_decimated per (foreshortened) cell.
      const double cell_px = shortest_side_px / card_cells;
      const float decimate = std::max(
          default_decimate,
          static_cast<float>(std::clamp(std::floor(cell_px / settings_.min_cell_px_decimated), 1.0,
                                        static_cast<double>(settings_.max_roi_decimate))));
      const int align = TileAlignment(decimate);
      const double depth = std::max(0.05, (X_CB * target.p_BT).z());
      // 3 sigma of the prediction, capped at half the card's image size: the loose
      // constant-velocity model would otherwise grow windows past the whole image, and a
      // target the window misses is searched in the full frame once it coasts.
      const double card_px = std::max(u1 - u0, v1 - v0);
      const double pad =
          settings_.roi_margin_px + std::min(3 * sigma_m * camera.fu / depth, 0.5 * card_px);
      const int x0 = static_cast<int>(std::floor((u0 - pad) / align)) * align;
      const int y0 = static_cast<int>(std::floor((v0 - pad) / align)) * align;
      const int x1 = static_cast<int>(std::ceil((u1 + pad) / align)) * align;
      const int y1 = static_cast<int>(std::ceil((v1 + pad) / align)) * align;
      const cv::Rect window = cv::Rect(x0, y0, x1 - x0, y1 - y0) &
                              cv::Rect(0, 0, camera.width_px, camera.height_px);
      if (window.area() > 0) {
        last_.windows[static_cast<std::size_t>(eye)].push_back({window, decimate});
      }
    }
  }
  // An eye with no window would search its whole image: that is a full frame anyway.
  return !last_.windows[0].empty() && !last_.windows[1].empty();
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
  if (roi) {
    last_.detection = detector_.Detect(frame, {std::span<const SearchWindow>(last_.windows[0]),
                                               std::span<const SearchWindow>(last_.windows[1])});
  } else {
    for (auto& w : last_.windows) w.clear();
    last_.detection = detector_.Detect(frame);
  }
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
