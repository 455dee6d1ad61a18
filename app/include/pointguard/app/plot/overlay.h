#pragma once
// Drawing helpers for the annotated stereo video: side-by-side composition and overlays of
// detections, tracked targets, gaze lines and projected capsules. All anti-aliased; points
// off the image are clipped by OpenCV, and non-finite points are skipped (a projection
// behind the camera is not an error).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace pointguard::app {

// Left and right images next to each other, both converted to BGR; the right image is
// scaled to the left's height when they differ. A thin separator marks the seam.
cv::Mat SideBySide(const cv::Mat& left, const cv::Mat& right);
// The same into `both`, whose pixels are reused when its size and type already fit (a video
// composes one such frame per perception frame).
void SideBySideInto(const cv::Mat& left, const cv::Mat& right, cv::Mat& both);

// The pixel offset of the right image in a SideBySide composition of `left`.
inline cv::Point2d RightImageOffset(const cv::Mat& left) { return {static_cast<double>(left.cols), 0.0}; }

// A polyline through image points [px] (sub-pixel precision); `closed` joins the ends
// (tag outlines). Segments with a non-finite end are left out.
void DrawPolyline(cv::Mat& image, const std::vector<cv::Point2d>& points_px, const cv::Scalar& color,
                  int thickness_px = 2, bool closed = false);

// Filled discs of radius `radius_px` at each point, with a dark rim for contrast.
void DrawPoints(cv::Mat& image, const std::vector<cv::Point2d>& points_px, const cv::Scalar& color,
                int radius_px = 4);

// Text on a translucent dark box, its top-left corner at `origin_px`, readable on any
// background.
void DrawLabel(cv::Mat& image, const std::string& text, cv::Point2d origin_px,
               const cv::Scalar& color = cv::Scalar(255, 255, 255), double scale = 0.55);

}  // namespace pointguard::app
