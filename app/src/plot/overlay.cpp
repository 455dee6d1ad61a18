#include "pointguard/app/plot/overlay.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace pointguard::app {
namespace {

constexpr int kShift = 4;  // 1/16 px
constexpr double kScale = 1 << kShift;

bool Finite(const cv::Point2d& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// Far-away points are clamped so the fixed-point conversion cannot overflow.
cv::Point Fixed(const cv::Point2d& p) {
  const auto clamp = [](double v) { return std::clamp(v, -1e6, 1e6); };
  return {cvRound(clamp(p.x) * kScale), cvRound(clamp(p.y) * kScale)};
}

cv::Mat ToBgr(const cv::Mat& image) {
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, image.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace

cv::Mat SideBySide(const cv::Mat& left, const cv::Mat& right) {
  const cv::Mat l = ToBgr(left);
  cv::Mat r = ToBgr(right);
  if (r.rows != l.rows && r.rows > 0) {
    cv::resize(r, r, cv::Size(std::max(1, cvRound(r.cols * static_cast<double>(l.rows) / r.rows)), l.rows));
  }
  cv::Mat both;
  cv::hconcat(l, r, both);
  cv::line(both, cv::Point(l.cols, 0), cv::Point(l.cols, both.rows - 1), cv::Scalar(40, 40, 40), 1);
  return both;
}

void DrawPolyline(cv::Mat& image, const std::vector<cv::Point2d>& points_px, const cv::Scalar& color,
                  int thickness_px, bool closed) {
  const std::size_t n = points_px.size();
  const std::size_t segments = closed && n > 2 ? n : (n > 0 ? n - 1 : 0);
  for (std::size_t i = 0; i < segments; ++i) {
    const cv::Point2d& a = points_px[i];
    const cv::Point2d& b = points_px[(i + 1) % n];
    if (!Finite(a) || !Finite(b)) continue;
    cv::line(image, Fixed(a), Fixed(b), color, thickness_px, cv::LINE_AA, kShift);
  }
}

void DrawPoints(cv::Mat& image, const std::vector<cv::Point2d>& points_px, const cv::Scalar& color,
                int radius_px) {
  for (const cv::Point2d& p : points_px) {
    if (!Finite(p)) continue;
    cv::circle(image, Fixed(p), (radius_px + 1) * static_cast<int>(kScale), cv::Scalar(20, 20, 20),
               cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(image, Fixed(p), radius_px * static_cast<int>(kScale), color, cv::FILLED, cv::LINE_AA, kShift);
  }
}

void DrawLabel(cv::Mat& image, const std::string& text, cv::Point2d origin_px, const cv::Scalar& color,
               double scale) {
  if (!Finite(origin_px) || text.empty()) return;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  const cv::Point origin(cvRound(origin_px.x), cvRound(origin_px.y));
  cv::Rect box(origin.x, origin.y, size.width + 8, size.height + baseline + 8);
  box &= cv::Rect(0, 0, image.cols, image.rows);
  if (!box.empty()) {
    cv::Mat region = image(box);
    cv::Mat dark(region.size(), region.type(), cv::Scalar::all(0));
    cv::addWeighted(dark, 0.55, region, 0.45, 0.0, region);
  }
  cv::putText(image, text, cv::Point(origin.x + 4, origin.y + 4 + size.height), cv::FONT_HERSHEY_SIMPLEX,
              scale, color, 1, cv::LINE_AA);
}

}  // namespace pointguard::app
