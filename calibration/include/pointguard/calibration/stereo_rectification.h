#pragma once
// Rectification of a StereoRig (cv::stereoRectify, zero disparity at infinity): both images
// re-projected onto one plane parallel to the baseline, so that a point seen in both lands on
// the same image row.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pointguard/calibration/camera_model.h"

namespace pointguard::calibration {

// Invariant: R0 and R1 rotate C0 and C1 coordinates into one common rectified orientation;
// P0 = [f 0 cu 0; 0 f cv 0; 0 0 1 0] and P1 equals P0 except P1(0, 3) = -f * baseline
// (ROS camera_info's Tx convention), baseline in the rig's length unit.
struct StereoRectification {
  cv::Size image_size;       // of the rectified images [px]
  cv::Matx33d R0, R1;        // C0 / C1 -> rectified frame (ROS rectification_matrix)
  cv::Matx34d P0, P1;        // rectified projections (ROS projection_matrix) [px]
  cv::Matx44d Q;             // (u, v, disparity, 1) -> homogeneous point in rectified C0
};

// alpha: 0 keeps only valid pixels (zoomed in), 1 keeps every source pixel (black borders).
// Uses cam0's resolution for both images.
StereoRectification RectifyStereo(const StereoRig& rig, double alpha = 0.0);

// Where a raw (distorted) pixel of a camera lands in its rectified image.
Eigen::Vector2d RectifyPixel(const CameraModel& camera, const cv::Matx33d& R, const cv::Matx34d& P,
                             const Eigen::Vector2d& uv_px);

// Mean |v0 - v1| [px] of matched raw pixels of the two cameras after rectification: zero for
// a perfect calibration and perfect corners. Returns 0 for no points.
double RectifiedEpipolarErrorPx(const StereoRig& rig, const StereoRectification& rectification,
                                const std::vector<Eigen::Vector2d>& uv0_px,
                                const std::vector<Eigen::Vector2d>& uv1_px);

// Remaps whole image pairs; the maps are computed once.
class StereoRectifier {
 public:
  StereoRectifier(const StereoRig& rig, const StereoRectification& rectification);
  // Bilinear remap of raw images of the rig's resolution into rectified images.
  void Rectify(const cv::Mat& raw0, const cv::Mat& raw1, cv::Mat& rectified0,
               cv::Mat& rectified1) const;

 private:
  cv::Mat map0x_, map0y_, map1x_, map1y_;
};

}  // namespace pointguard::calibration
