#include "pointguard/perception/stereo_tag_detector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pointguard/calibration/apriltag_family.h"
#include "skew.h"

namespace pointguard::perception {

using internal::Hat;

namespace {

// The image of the tag centre: where the diagonals of the (undistorted) quad cross.
Eigen::Vector2d QuadCentre(const Corners2d& xy) {
  const Eigen::Vector3d d0 = xy[0].homogeneous().cross(xy[2].homogeneous());
  const Eigen::Vector3d d1 = xy[1].homogeneous().cross(xy[3].homogeneous());
  const Eigen::Vector3d c = d0.cross(d1);
  if (std::abs(c.z()) < 1e-15) return (xy[0] + xy[1] + xy[2] + xy[3]) / 4;
  return c.head<2>() / c.z();
}

}  // namespace

std::string_view SightingStatusName(SightingStatus status) {
  switch (status) {
    case SightingStatus::kTriangulated: return "triangulated";
    case SightingStatus::kLeftOnly: return "left_only";
    case SightingStatus::kRightOnly: return "right_only";
    case SightingStatus::kEpipolarMismatch: return "epipolar_mismatch";
    case SightingStatus::kNegativeDepth: return "negative_depth";
    case SightingStatus::kOutOfRange: return "out_of_range";
    case SightingStatus::kInconsistentFit: return "inconsistent_fit";
  }
  return "unknown";
}

void ValidateStereoTagDetectorSettings(const StereoTagDetectorSettings& s) {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw std::invalid_argument("stereo tag detector: " + field + ": " + std::to_string(value) +
                                " " + rule);
  };
  calibration::ValidateAprilTagDetectorSettings(s.detector);
  if (!(s.min_decision_margin >= 0)) fail("min_decision_margin", s.min_decision_margin, "must be >= 0");
  // The same range as the detector's own (detect --max-hamming).
  if (s.max_hamming < 0 || s.max_hamming > calibration::kMaxHamming) {
    throw std::invalid_argument("stereo tag detector: max_hamming: " + std::to_string(s.max_hamming) +
                                " must be in 0.." + std::to_string(calibration::kMaxHamming));
  }
  if (!(s.max_epipolar_error_px > 0)) fail("max_epipolar_error_px", s.max_epipolar_error_px, "must be > 0");
  if (!(s.min_depth_m >= 0)) fail("min_depth_m", s.min_depth_m, "must be >= 0");
  if (!(s.max_depth_m > s.min_depth_m)) fail("max_depth_m", s.max_depth_m, "must be above min_depth_m");
  if (!(s.max_fit_rms_px > 0)) fail("max_fit_rms_px", s.max_fit_rms_px, "must be > 0");
  const TagTemplateSettings& t = s.template_fit;
  if (!(t.min_cell_px > 0)) fail("template_fit.min_cell_px", t.min_cell_px, "must be > 0");
  if (!(t.max_cell_px >= t.min_cell_px)) fail("template_fit.max_cell_px", t.max_cell_px, "must be >= min_cell_px");
  if (!(t.margin_cells >= 0 && t.margin_cells <= 1)) fail("template_fit.margin_cells", t.margin_cells, "must be in [0, 1]");
  if (t.passes < 1 || t.passes > 10) fail("template_fit.passes", t.passes, "must be in 1..10");
  if (t.max_iterations < 1 || t.max_iterations > 1000) fail("template_fit.max_iterations", t.max_iterations, "must be in 1..1000");
  if (!(t.max_shift_px > 0)) fail("template_fit.max_shift_px", t.max_shift_px, "must be > 0");
}

const TagSighting* StereoDetection::Find(int id) const {
  for (const TagSighting& s : sightings) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

namespace {

StereoTagDetectorSettings ValidatedSettings(StereoTagDetectorSettings settings, const std::string& family) {
  ValidateStereoTagDetectorSettings(settings);
  settings.detector.family = family;
  // Decodes with more corrected bits than max_hamming are dropped, so libapriltag need not
  // find them: its tag36h11 table holds 37 entries a code for 1 bit, 667 for 2 (0.1 s and
  // ~9 MB to build). A kept decode comes out the same: the family's codes differ in >= 11 bits
  // under every rotation, so no rotation of a quad within 1 bit of one code is within 2 of
  // another, and overlapping duplicates of an id resolve to the fewest corrected bits.
  settings.detector.max_hamming = std::min(settings.detector.max_hamming, settings.max_hamming);
  return settings;
}

}  // namespace

StereoTagDetector::StereoTagDetector(const calibration::StereoRig& rig,
                                     const datasets::TargetsDescription& targets,
                                     const StereoTagDetectorSettings& settings)
    : rig_(rig),
      targets_(targets),
      settings_(ValidatedSettings(settings, targets.tag_family)),
      detector_(settings_.detector),
      undistorted_{UndistortedPixelMap(rig.cam0), UndistortedPixelMap(rig.cam1)} {
  if (!(targets_.tag_size_m > 0)) {
    throw std::invalid_argument("targets0: tag_size: " + std::to_string(targets_.tag_size_m) +
                                " must be > 0");
  }
  const calibration::TagFamily family(targets_.tag_family);
  cells_across_border_ = family.width_at_border();
  cells_total_ = family.total_width();
  for (const datasets::TargetSpec& target : targets_.targets) {
    templates_.emplace_back(target.id, TagTemplate(family.Bitmap(target.id), cells_across_border_));
  }
  X_C0C1_ = rig_.X_C0C1();
  X_C1C0_ = X_C0C1_.inverse();
  E_ = Hat(X_C1C0_.translation()) * X_C1C0_.linear();
}

StereoDetection StereoTagDetector::Detect(const datasets::StereoFrame& frame) {
  return Detect(frame, std::array<std::span<const SearchWindow>, 2>{});
}

StereoDetection StereoTagDetector::Detect(const datasets::StereoFrame& frame,
                                          const std::array<std::span<const cv::Rect>, 2>& windows) {
  std::array<std::vector<SearchWindow>, 2> search;
  for (std::size_t e = 0; e < 2; ++e) {
    for (const cv::Rect& rect : windows[e]) search[e].push_back({rect, 0.0f});
  }
  return Detect(frame, {std::span<const SearchWindow>(search[0]),
                        std::span<const SearchWindow>(search[1])});
}

StereoDetection StereoTagDetector::Detect(const datasets::StereoFrame& frame,
                                          const std::array<std::span<const SearchWindow>, 2>& windows) {
  StereoDetection result;
  result.t_ns = frame.t_ns;
  result.index = frame.index;
  result.full_frame = windows[0].empty() && windows[1].empty();
  for (auto& eye : eyes_) eye.clear();
  DetectEye(0, frame.left, windows[0], result.full_frame, eyes_[0], result);
  DetectEye(1, frame.right, windows[1], result.full_frame, eyes_[1], result);
  Match(result);
  return result;
}

void StereoTagDetector::Extend(const datasets::StereoFrame& frame,
                               const std::array<std::span<const SearchWindow>, 2>& windows,
                               StereoDetection& result) {
  if (windows[0].empty() && windows[1].empty()) return;
  DetectEye(0, frame.left, windows[0], false, eyes_[0], result);
  DetectEye(1, frame.right, windows[1], false, eyes_[1], result);
  result.sightings.clear();
  Match(result);
}

void StereoTagDetector::DetectEye(int eye, const cv::Mat& image, std::span<const SearchWindow> windows,
                                  bool full, std::vector<EyeDetection>& out,
                                  StereoDetection& result) {
  auto accept = [&](const calibration::TagDetection& det) {
    if (targets_.Find(det.id) == nullptr) {
      ++result.ignored_detections;
      return;
    }
    if (det.hamming > settings_.max_hamming || det.decision_margin < settings_.min_decision_margin) {
      ++result.weak_detections;
      return;
    }
    UndistortedPixelMap& map = undistorted_[static_cast<std::size_t>(eye)];
    const RefinedCorners refined = SmallTag(det.corners_px)
                                       ? FitTagTemplate(image, map, det.corners_px, Template(det.id),
                                                        settings_.template_fit)
                                       : RefineTagCorners(image, map, det.corners_px, cells_across_border_,
                                                          settings_.refinement);
    const EyeDetection found{det.id, refined.px, refined.xy, refined.refined_edges, refined.edge_rms};
    // Overlapping windows can find the same tag twice, once with a worse quad (a window's
    // edge cuts its neighbourhood): keep the one whose edges refined, and fitted best.
    for (EyeDetection& seen : out) {
      if (seen.id != det.id || (seen.px[0] - refined.px[0]).norm() > 3.0) continue;
      if (found.refined_edges > seen.refined_edges ||
          (found.refined_edges == seen.refined_edges && found.edge_rms < seen.edge_rms)) {
        seen = found;
      }
      return;
    }
    out.push_back(found);
  };
  if (full) {
    for (const calibration::TagDetection& det : detector_.Detect(image)) accept(det);
  } else {
    for (const SearchWindow& window : windows) {
      const float decimate = window.quad_decimate > 0 ? window.quad_decimate : settings_.detector.quad_decimate;
      for (const calibration::TagDetection& det : detector_.Detect(image, window.rect, decimate)) accept(det);
    }
  }
}

bool StereoTagDetector::SmallTag(const Corners2d& corners_px) const {
  if (!settings_.refinement.enabled || !settings_.template_fit.enabled) return false;
  double perimeter = 0;
  for (int k = 0; k < 4; ++k) perimeter += (corners_px[(k + 1) % 4] - corners_px[k]).norm();
  return perimeter / 4 / cells_across_border_ < settings_.template_fit.max_cell_px;
}

const TagTemplate& StereoTagDetector::Template(int id) const {
  for (const auto& [target_id, tag] : templates_) {
    if (target_id == id) return tag;
  }
  throw std::logic_error("no tag template for id " + std::to_string(id));  // accept() checks the id
}

double StereoTagDetector::EpipolarErrorPx(const Corners2d& xy0, const Corners2d& xy1) const {
  auto distance = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector3d line = E_ * a.homogeneous();
    return std::abs(b.homogeneous().dot(line)) / line.head<2>().norm();
  };
  double worst = distance(QuadCentre(xy0), QuadCentre(xy1));
  for (int k = 0; k < 4; ++k) worst = std::max(worst, distance(xy0[k], xy1[k]));
  return worst * std::sqrt(rig_.cam1.fu * rig_.cam1.fv);
}

void StereoTagDetector::Match(StereoDetection& result) const {
  const double f0 = std::sqrt(rig_.cam0.fu * rig_.cam0.fv);
  const double f1 = std::sqrt(rig_.cam1.fu * rig_.cam1.fv);
  for (const datasets::TargetSpec& target : targets_.targets) {
    TagSighting sighting;
    sighting.id = target.id;
    // The pair of left/right detections of this id that agrees best with the epipolar geometry
    // (an id printed twice, or a reflection, gives several).
    const EyeDetection* best0 = nullptr;
    const EyeDetection* best1 = nullptr;
    double best_error = 0;
    for (const EyeDetection& d0 : eyes_[0]) {
      if (d0.id != target.id) continue;
      sighting.seen[0] = true;
      if (best0 == nullptr) best0 = &d0;
      for (const EyeDetection& d1 : eyes_[1]) {
        if (d1.id != target.id) continue;
        const double error = EpipolarErrorPx(d0.xy, d1.xy);
        if (best1 == nullptr || error < best_error) {
          best0 = &d0;
          best1 = &d1;
          best_error = error;
        }
      }
    }
    for (const EyeDetection& d1 : eyes_[1]) {
      if (d1.id == target.id) {
        sighting.seen[1] = true;
        if (best1 == nullptr) best1 = &d1;
      }
    }
    if (!sighting.seen[0] && !sighting.seen[1]) continue;
    if (best0 != nullptr) sighting.corners_px[0] = best0->px;
    if (best1 != nullptr) sighting.corners_px[1] = best1->px;
    if (!sighting.seen[0] || !sighting.seen[1]) {
      sighting.status = sighting.seen[0] ? SightingStatus::kLeftOnly : SightingStatus::kRightOnly;
      result.sightings.push_back(sighting);
      continue;
    }
    sighting.epipolar_error_px = best_error;
    if (best_error > settings_.max_epipolar_error_px) {
      sighting.status = SightingStatus::kEpipolarMismatch;
      result.sightings.push_back(sighting);
      continue;
    }
    const std::optional<StereoTagFit> fit = FitTagPoseStereo(
        X_C0C1_, best0->xy, best1->xy, f0, f1, targets_.tag_size_m, settings_.fit);
    if (!fit || fit->X_C0T.translation().z() < settings_.min_depth_m) {
      sighting.status = SightingStatus::kNegativeDepth;
    } else if (fit->X_C0T.translation().z() > settings_.max_depth_m) {
      sighting.status = SightingStatus::kOutOfRange;
      sighting.depth_m = fit->X_C0T.translation().z();
    } else {
      sighting.depth_m = fit->X_C0T.translation().z();
      sighting.rms_px = fit->rms_px;
      sighting.X_BT = rig_.X_BC0 * fit->X_C0T;
      sighting.p_BT = sighting.X_BT.translation();
      const Eigen::Matrix3d R_BC0 = rig_.X_BC0.linear();
      sighting.covariance_p_BT = R_BC0 * fit->covariance_p_C0T * R_BC0.transpose();
      sighting.status = fit->rms_px > settings_.max_fit_rms_px ? SightingStatus::kInconsistentFit
                                                               : SightingStatus::kTriangulated;
    }
    result.sightings.push_back(sighting);
  }
}

}  // namespace pointguard::perception
