#pragma once
// Poses of square AprilTags from their corners: monocular (IPPE + refinement) and the joint
// stereo fit of the tag's known square to both views.
//
// Tag frame T (libapriltag's): origin at the tag centre, x along the bitmap's columns, y along
// its rows, z into the tag (away from a camera that sees it). Corner k of a detection
// (libapriltag's order) is TagCornersInTag(size)[k].
#include <array>
#include <optional>

#include <Eigen/Geometry>

#include "pointguard/calibration/camera_model.h"

namespace pointguard::perception {

using Corners2d = std::array<Eigen::Vector2d, 4>;

// p_T of the four corners of the outer black border of edge `tag_size_m` [m].
std::array<Eigen::Vector3d, 4> TagCornersInTag(double tag_size_m);

// X_CT from the four corner pixels of one detection (distorted, as detected), by OpenCV's
// IPPE for squares followed by Levenberg-Marquardt refinement. nullopt when no solution puts
// the tag in front of the camera.
std::optional<Eigen::Isometry3d> EstimateTagPoseMono(const calibration::CameraModel& camera,
                                                     const Corners2d& corners_px,
                                                     double tag_size_m);

// The joint fit of a tag to both views.
// Invariant: X_C0T minimises the sum over both cameras and the four corners of the squared
// reprojection error, measured in pixels (normalised error times that camera's focal length);
// rms_px is the root mean square of those 8 errors; covariance_p_C0T is the covariance of
// X_C0T.translation() [m^2] for corner noise of the observed rms (at least `sigma_floor_px`).
struct StereoTagFit {
  Eigen::Isometry3d X_C0T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d covariance_p_C0T = Eigen::Matrix3d::Zero();  // [m^2]
  double rms_px = 0;
  int iterations = 0;
};

struct StereoTagFitSettings {
  int max_iterations = 10;
  double sigma_floor_px = 0.05;  // corner noise assumed at least [px] in the covariance
};

// Fits the tag's square (edge tag_size_m [m]) to undistorted normalised corners xy0 (cam0)
// and xy1 (cam1), both in libapriltag's order. The start comes from triangulating the corners;
// Gauss-Newton with Levenberg damping on SE(3) then refines it. f0_px/f1_px are the cameras'
// focal lengths, to weigh the views by their pixels. nullopt when the corners cannot be
// triangulated (parallel rays, behind a camera) or the fit diverges.
std::optional<StereoTagFit> FitTagPoseStereo(const Eigen::Isometry3d& X_C0C1,
                                             const Corners2d& xy0, const Corners2d& xy1,
                                             double f0_px, double f1_px, double tag_size_m,
                                             const StereoTagFitSettings& settings = {});

}  // namespace pointguard::perception
