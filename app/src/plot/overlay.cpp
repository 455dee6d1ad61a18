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

// Converts into `out` in place (a view into a larger image stays a view).
void ConvertToBgr(const cv::Mat& image, cv::Mat& out) {
  if (image.channels() == 3) {
    image.copyTo(out);
  } else {
    cv::cvtColor(image, out, image.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  }
}

}  // namespace

cv::Mat SideBySide(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat both;
  SideBySideInto(left, right, both);
  return both;
}

void SideBySideInto(const cv::Mat& left, const cv::Mat& right, cv::Mat& both) {
  const int right_cols = right.rows == left.rows || right.rows <= 0
                             ? right.cols
                             : std::max(1, cvRound(right.cols * static_cast<double>(left.rows) / right.rows));
  both.create(left.rows, left.cols + right_cols, CV_8UC3);
  cv::Mat left_half = both(cv::Rect(0, 0, left.cols, left.rows));
  cv::Mat right_half = both(cv::Rect(left.cols, 0, right_cols, left.rows));
  ConvertToBgr(left, left_half);
  if (right.rows == left.rows) {
    ConvertToBgr(right, right_half);
  } else {
    cv::Mat bgr;
    ConvertToBgr(right, bgr);
    cv::resize(bgr, right_half, right_half.size());
  }
  cv::line(both, cv::Point(left.cols, 0), cv::Point(left.cols, both.rows - 1), cv::Scalar(40, 40, 40), 1);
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
