#include "pointguard/perception/target_perception.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pointguard::perception {
namespace {

// libapriltag thresholds in 4x4-pixel tiles of the decimated image: windows aligned to them
// see the same quads as the full frame.
int TileAlignment(const calibration::AprilTagDetectorSettings& settings) {
  return std::max(4, static_cast<int>(std::lround(4 * std::max(1.0f, settings.quad_decimate))));
}

}  // namespace

void ValidateTargetPerceptionSettings(const TargetPerceptionSettings& s) {
  ValidateStereoTagDetectorSettings(s.detection);
  ValidateTrackerSettings(s.tracking);
  if (s.full_frame_every < 1) {
    throw std::invalid_argument("perception: full_frame_every: " +
                                std::to_string(s.full_frame_every) + " must be >= 1");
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
  const double card_half_m = 0.5 * detector_.targets().tag_size_m *
                             (detector_.cells_total() + 2.0) / detector_.cells_across_border();
  const int align = TileAlignment(settings_.detection.detector);
  for (std::size_t i = 0; i < tracker_.size(); ++i) {
    const TrackedTarget target = tracker_.Predict(i, t_ns);
    if (target.state != TrackState::kTracking) return false;
    const double sigma_m = std::sqrt(std::max(0.0, target.covariance_p_BT.trace()));
    for (int eye = 0; eye < 2; ++eye) {
      const calibration::CameraModel& camera = eye == 0 ? rig.cam0 : rig.cam1;
      const Eigen::Isometry3d X_CB = (eye == 0 ? rig.X_BC0 : rig.X_BC1).inverse();
      double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
          const Eigen::Vector3d p_BK =
              target.p_BT + R_BT_[i] * Eigen::Vector3d(sx * card_half_m, sy * card_half_m, 0);
          const auto uv = camera.Project(X_CB * p_BK);
          if (!uv) return false;  // part of the card behind the camera: search everything
          u0 = std::min(u0, uv->x());
          u1 = std::max(u1, uv->x());
          v0 = std::min(v0, uv->y());
          v1 = std::max(v1, uv->y());
        }
      }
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
      if (window.area() > 0) last_.windows[eye].push_back(window);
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
    last_.detection = detector_.Detect(frame, {std::span<const cv::Rect>(last_.windows[0]),
                                               std::span<const cv::Rect>(last_.windows[1])});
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
