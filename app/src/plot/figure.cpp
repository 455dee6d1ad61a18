#include "pointguard/app/plot/figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>


namespace pointguard::app {
namespace {

// Layout [px]. Hershey Simplex at these scales reads well at 1600 px wide.
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.55;
constexpr double kLabelScale = 0.65;
constexpr double kTitleScale = 0.85;
constexpr int kLeft = 124, kRight = 36, kTitleHeight = 58, kGap = 26, kBottom = 82;
constexpr int kEventRowHeight = 22, kMaxEventRows = 3;
constexpr int kSubpixelBits = 4;  // polylines at 1/16 px, anti-aliased
const cv::Scalar kWhite{255, 255, 255};
const cv::Scalar kGridColor{228, 228, 228};
const cv::Scalar kAxisColor{70, 70, 70};
const cv::Scalar kTextColor{40, 40, 40};

struct Range {
  double lo = 0.0;
  double hi = 1.0;
  double Fraction(double v) const { return (v - lo) / (hi - lo); }
};

cv::Size TextSize(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

void PutText(cv::Mat& image, const std::string& text, cv::Point origin, double scale,
             const cv::Scalar& color, int thickness = 1) {
  cv::putText(image, text, origin, kFont, scale, color, thickness, cv::LINE_AA);
}

void DrawDashed(cv::Mat& image, cv::Point2d a, cv::Point2d b, const cv::Scalar& color,
                int thickness, double dash = 10.0, double gap = 6.0) {
  const cv::Point2d d = b - a;
  const double length = std::hypot(d.x, d.y);
  if (length <= 0.0) return;
  const cv::Point2d u = d / length;
  const double scale = 1 << kSubpixelBits;
  for (double s = 0.0; s < length; s += dash + gap) {
    const cv::Point2d p = a + u * s;
    const cv::Point2d q = a + u * std::min(s + dash, length);
    cv::line(image, cv::Point(cvRound(p.x * scale), cvRound(p.y * scale)),
             cv::Point(cvRound(q.x * scale), cvRound(q.y * scale)), color, thickness, cv::LINE_AA,
             kSubpixelBits);
  }
}

void DrawLine(cv::Mat& image, cv::Point2d a, cv::Point2d b, const cv::Scalar& color,
              int thickness, LineStyle style) {
  if (style == LineStyle::kDashed) {
    DrawDashed(image, a, b, color, thickness);
    return;
  }
  const double scale = 1 << kSubpixelBits;
  cv::line(image, cv::Point(cvRound(a.x * scale), cvRound(a.y * scale)),
           cv::Point(cvRound(b.x * scale), cvRound(b.y * scale)), color, thickness, cv::LINE_AA,
           kSubpixelBits);
}

// Blends a filled rectangle into the image (OpenCV has no alpha drawing).
void FillBlended(cv::Mat& image, cv::Rect rect, const cv::Scalar& color, double opacity) {
  rect &= cv::Rect(0, 0, image.cols, image.rows);
  if (rect.empty()) return;
  cv::Mat region = image(rect);
  cv::Mat fill(region.size(), region.type(), color);
  cv::addWeighted(fill, opacity, region, 1.0 - opacity, 0.0, region);
}

// Text turned 90 degrees counter-clockwise, centred on `centre`.
void PutVerticalText(cv::Mat& image, const std::string& text, cv::Point centre, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat horizontal(size.height + baseline + 6, size.width + 6, CV_8UC3, kWhite);
  PutText(horizontal, text, cv::Point(3, size.height + 3), scale, kTextColor);
  cv::Mat vertical;
  cv::rotate(horizontal, vertical, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect target(centre.x - vertical.cols / 2, centre.y - vertical.rows / 2, vertical.cols,
                  vertical.rows);
  target &= cv::Rect(0, 0, image.cols, image.rows);
  vertical(cv::Rect(0, 0, target.width, target.height)).copyTo(image(target));
}

Range YRange(const Panel& panel) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Series& s : panel.series) {
    for (const double y : s.y) {
      if (!std::isfinite(y)) continue;
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  }
  for (const ReferenceLine& r : panel.references) {
    if (!std::isfinite(r.y)) continue;
    lo = std::min(lo, r.y);
    hi = std::max(hi, r.y);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;  // no data at all
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double half = std::abs(hi) > 0.0 ? 0.1 * std::abs(hi) : 1.0;  // a constant series
    lo -= half;
    hi += half;
  }
  // Padding keeps curves that touch their extremes (F = 0 outside the yellow zone) off the frame.
  const double pad = 0.06 * (hi - lo);
  Range range{panel.y_min.value_or(lo - pad), panel.y_max.value_or(hi + pad)};
  return range;
}

Range XRange(const Figure& figure) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Panel& panel : figure.panels) {
    for (const Series& s : panel.series) {
      for (const double x : s.x) {
        if (!std::isfinite(x)) continue;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  if (hi <= lo) hi = lo + 1.0;
  return {figure.x_min.value_or(lo), figure.x_max.value_or(hi)};
}

std::vector<double> TicksWithin(const Range& range, int target) {
  std::vector<double> ticks = NiceTicks(range.lo, range.hi, target);
  const double eps = 1e-9 * (range.hi - range.lo);
  std::erase_if(ticks, [&](double t) { return t < range.lo - eps || t > range.hi + eps; });
  return ticks;
}

// Pixel coordinates inside a plot rectangle, clamped far outside it so that int conversion
// cannot overflow (OpenCV clips what lies outside the image).
cv::Point2d ToPixel(const cv::Rect& rect, const Range& xr, const Range& yr, double x, double y) {
  const double px = rect.x + xr.Fraction(x) * rect.width;
  const double py = rect.y + rect.height - yr.Fraction(y) * rect.height;
  return {std::clamp(px, -1e5, 1e5), std::clamp(py, -1e5, 1e5)};
}

// Dashes along the arc length of a polyline (points in 1/16 px), so that dense series dash
// as evenly as sparse ones.
void DrawDashedPolyline(cv::Mat& image, const std::vector<cv::Point>& points, const cv::Scalar& color,
                        int thickness, double dash = 12.0, double gap = 7.0) {
  const double scale = 1 << kSubpixelBits;
  double phase = 0.0;  // [px] position within the current dash + gap period
  for (std::size_t i = 1; i < points.size(); ++i) {
    const cv::Point2d a(points[i - 1].x / scale, points[i - 1].y / scale);
    const cv::Point2d b(points[i].x / scale, points[i].y / scale);
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    double s = 0.0;
    while (s < length) {
      const double left_in_phase = phase < dash ? dash - phase : dash + gap - phase;
      const double step = std::min(left_in_phase, length - s);
      if (phase < dash) {
        const cv::Point2d p = a + (b - a) * (s / length);
        const cv::Point2d q = a + (b - a) * ((s + step) / length);
        cv::line(image, cv::Point(cvRound(p.x * scale), cvRound(p.y * scale)),
                 cv::Point(cvRound(q.x * scale), cvRound(q.y * scale)), color, thickness,
                 cv::LINE_AA, kSubpixelBits);
      }
      s += step;
      phase = std::fmod(phase + step, dash + gap);
    }
  }
}

}  // namespace

void SimplifyPolylineForRaster(std::vector<cv::Point>& points, int subpixel_bits) {
  std::size_t out = 0;
  std::size_t begin = 0;
  while (begin < points.size()) {
    const int column = points[begin].x >> subpixel_bits;
    std::size_t end = begin + 1, low = begin, high = begin;
    for (; end < points.size() && (points[end].x >> subpixel_bits) == column; ++end) {
      if (points[end].y < points[low].y) low = end;
      if (points[end].y > points[high].y) high = end;
    }
    if (end - begin <= 4) {
      for (std::size_t i = begin; i < end; ++i) points[out++] = points[i];
    } else {
      const cv::Point first = points[begin], last = points[end - 1];
      const cv::Point a = points[std::min(low, high)], b = points[std::max(low, high)];
      points[out++] = first;
      if (std::min(low, high) != begin) points[out++] = a;
      if (std::max(low, high) != end - 1 && high != low) points[out++] = b;
      points[out++] = last;
    }
    begin = end;
  }
  points.resize(out);
}

namespace {

void DrawSeries(cv::Mat& canvas, const cv::Rect& rect, const Range& xr, const Range& yr,
                const Series& series) {
  cv::Mat plot = canvas(rect);  // drawing into the view clips to the plot area
  const cv::Rect local(0, 0, rect.width, rect.height);
  const double scale = 1 << kSubpixelBits;
  std::vector<cv::Point> run;
  const auto flush = [&] {
    if (run.size() == 1) {
      cv::circle(plot, run[0], series.thickness_px * static_cast<int>(scale), series.color,
                 cv::FILLED, cv::LINE_AA, kSubpixelBits);
    } else if (run.size() > 1 && series.style == LineStyle::kSolid) {
      SimplifyPolylineForRaster(run, kSubpixelBits);
      cv::polylines(plot, run, false, series.color, series.thickness_px, cv::LINE_AA, kSubpixelBits);
    } else if (run.size() > 1) {
      SimplifyPolylineForRaster(run, kSubpixelBits);
      DrawDashedPolyline(plot, run, series.color, series.thickness_px);
    }
    run.clear();
  };
  for (std::size_t i = 0; i < series.x.size(); ++i) {
    if (!std::isfinite(series.x[i]) || !std::isfinite(series.y[i])) {
      flush();
      continue;
    }
    const cv::Point2d p = ToPixel(local, xr, yr, series.x[i], series.y[i]);
    run.emplace_back(cvRound(p.x * scale), cvRound(p.y * scale));
  }
  flush();
}

// The legend goes to the corner of the plot that hides the fewest data points and lines.
void DrawLegend(cv::Mat& canvas, const cv::Rect& rect, const Range& xr, const Range& yr, const Panel& panel) {
  std::vector<const Series*> entries;
  for (const Series& s : panel.series) {
    if (!s.label.empty()) entries.push_back(&s);
  }
  if (entries.empty()) return;
  int text_width = 0;
  for (const Series* s : entries) text_width = std::max(text_width, TextSize(s->label, kTickScale).width);
  constexpr int kRow = 24, kSwatch = 34, kPad = 10;
  const cv::Size size(text_width + kSwatch + 3 * kPad, static_cast<int>(entries.size()) * kRow + kPad);
  const int left = rect.x + 8, right = rect.x + rect.width - size.width - 8;
  const int top = rect.y + 8, bottom = rect.y + rect.height - size.height - 8;
  cv::Rect box;
  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  for (const cv::Point corner : {cv::Point(right, top), cv::Point(left, top), cv::Point(right, bottom),
                                 cv::Point(left, bottom)}) {
    const cv::Rect candidate(corner, size);
    std::size_t hidden = 0;
    for (const Series& s : panel.series) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const cv::Point2d p = ToPixel(rect, xr, yr, s.x[i], s.y[i]);
        if (std::isfinite(s.y[i]) && candidate.contains(cv::Point(cvRound(p.x), cvRound(p.y)))) ++hidden;
      }
    }
    for (const ReferenceLine& r : panel.references) {  // a line costs as much as a curve across the box
      const double y = ToPixel(rect, xr, yr, xr.lo, r.y).y;
      if (std::isfinite(r.y) && y >= candidate.y && y <= candidate.y + candidate.height) {
        hidden += static_cast<std::size_t>(candidate.width);
      }
    }
    if (hidden < fewest) {
      fewest = hidden;
      box = candidate;
    }
  }
  FillBlended(canvas, box, kWhite, 0.88);
  cv::rectangle(canvas, box, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = box.y + kPad / 2 + static_cast<int>(i) * kRow + kRow / 2;
    const cv::Point2d a(box.x + kPad, y), b(box.x + kPad + kSwatch, y);
    DrawLine(canvas, a, b, entries[i]->color, entries[i]->thickness_px + 1, entries[i]->style);
    PutText(canvas, entries[i]->label, cv::Point(box.x + 2 * kPad + kSwatch, y + 6), kTickScale,
            kTextColor);
  }
}

// Event labels in up to kMaxEventRows rows above the top panel; a label goes to the lowest
// row where it does not overlap its left neighbour, and stays unlabelled if none is free.
int EventRows(const Figure& figure) {
  const bool any = std::any_of(figure.events.begin(), figure.events.end(),
                               [](const EventMarker& e) { return !e.label.empty(); });
  return any ? kMaxEventRows : 0;
}

void DrawEventLabels(cv::Mat& canvas, const cv::Rect& top_rect, const Range& xr,
                     const std::vector<EventMarker>& events) {
  std::vector<int> row_end(kMaxEventRows, std::numeric_limits<int>::min());
  std::vector<const EventMarker*> sorted;
  for (const EventMarker& e : events) {
    if (!e.label.empty() && std::isfinite(e.x) && e.x >= xr.lo && e.x <= xr.hi) sorted.push_back(&e);
  }
  std::sort(sorted.begin(), sorted.end(),
            [](const EventMarker* a, const EventMarker* b) { return a->x < b->x; });
  for (const EventMarker* e : sorted) {
    const int x = cvRound(ToPixel(top_rect, xr, {0, 1}, e->x, 0).x);
    const cv::Size size = TextSize(e->label, kTickScale);
    const int left = std::clamp(x - size.width / 2, 4, canvas.cols - size.width - 4);
    for (int row = 0; row < kMaxEventRows; ++row) {
      if (left <= row_end[static_cast<std::size_t>(row)] + 12) continue;
      row_end[static_cast<std::size_t>(row)] = left + size.width;
      const int baseline = top_rect.y - 8 - row * kEventRowHeight;
      cv::line(canvas, cv::Point(x, baseline + 3), cv::Point(x, top_rect.y), e->color, 1, cv::LINE_AA);
      PutText(canvas, e->label, cv::Point(left, baseline - 2), kTickScale, e->color);
      break;
    }
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  target = std::max(target, 2);
  const double raw = (hi - lo) / target;
  const int exponent = static_cast<int>(std::floor(std::log10(raw)));
  const double magnitude = std::pow(10.0, exponent);
  double mantissa = 1.0;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    mantissa = m;
    if (m * magnitude >= raw) break;
  }
  const double step = mantissa * magnitude;
  // k * mantissa is an integer, and dividing it by an exact power of ten rounds once, so the
  // ticks print as "0.6", not "0.6000000000000001".
  const double inverse = std::pow(10.0, -exponent);
  const auto tick = [&](double k) { return exponent < 0 ? k * mantissa / inverse : k * mantissa * magnitude; };
  const double first = std::floor(lo / step + 1e-9);
  const double last = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last; k += 1.0) ticks.push_back(k == 0.0 ? 0.0 : tick(k));
  return ticks;
}

std::string FormatTick(double value, double step) {
  char text[32];
  const double magnitude = std::max(std::abs(value), std::abs(step));
  if (magnitude != 0.0 && (magnitude >= 1e6 || std::abs(step) < 1e-4)) {
    std::snprintf(text, sizeof text, "%.3g", value);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(std::abs(step)) + 1e-9)));
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
  }
  return text;
}

cv::Mat RenderFigure(const Figure& figure) {
  if (figure.panels.empty()) throw std::invalid_argument("RenderFigure: the figure has no panels");
  for (const Panel& panel : figure.panels) {
    for (const Series& s : panel.series) {
      if (s.x.size() != s.y.size()) {
        throw std::invalid_argument("RenderFigure: series '" + s.label + "' has " +
                                    std::to_string(s.x.size()) + " x and " +
                                    std::to_string(s.y.size()) + " y values");
      }
    }
  }
  const int panels = static_cast<int>(figure.panels.size());
  const int events_height = EventRows(figure) * kEventRowHeight + (EventRows(figure) > 0 ? 6 : 0);
  const int top = kTitleHeight + events_height;
  const int height = top + panels * figure.panel_height_px + (panels - 1) * kGap + kBottom;
  cv::Mat canvas(height, figure.width_px, CV_8UC3, kWhite);
  const int plot_width = figure.width_px - kLeft - kRight;

  const cv::Size title_size = TextSize(figure.title, kTitleScale, 2);
  PutText(canvas, figure.title, cv::Point((figure.width_px - title_size.width) / 2, 38), kTitleScale,
          kTextColor, 2);

  const Range xr = XRange(figure);
  const std::vector<double> x_ticks = TicksWithin(xr, 10);
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : xr.hi - xr.lo;

  for (int i = 0; i < panels; ++i) {
    const Panel& panel = figure.panels[static_cast<std::size_t>(i)];
    const cv::Rect rect(kLeft, top + i * (figure.panel_height_px + kGap), plot_width,
                        figure.panel_height_px);
    const Range yr = YRange(panel);
    const std::vector<double> y_ticks = TicksWithin(yr, 5);
    const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : yr.hi - yr.lo;

    for (const Band& band : panel.bands) {
      const double y0 = ToPixel(rect, xr, yr, xr.lo, std::min(band.y_high, yr.hi)).y;
      const double y1 = ToPixel(rect, xr, yr, xr.lo, std::max(band.y_low, yr.lo)).y;
      if (y1 > y0) {
        FillBlended(canvas, cv::Rect(rect.x, cvRound(y0), rect.width, cvRound(y1 - y0)), band.color,
                    band.opacity);
      }
    }
    for (const double t : x_ticks) {
      const double x = ToPixel(rect, xr, yr, t, 0).x;
      cv::line(canvas, cv::Point(cvRound(x), rect.y), cv::Point(cvRound(x), rect.y + rect.height),
               kGridColor, 1);
    }
    for (const double t : y_ticks) {
      const int y = cvRound(ToPixel(rect, xr, yr, 0, t).y);
      cv::line(canvas, cv::Point(rect.x, y), cv::Point(rect.x + rect.width, y), kGridColor, 1);
      cv::line(canvas, cv::Point(rect.x - 6, y), cv::Point(rect.x, y), kAxisColor, 1);
      const std::string label = FormatTick(t, y_step);
      const cv::Size size = TextSize(label, kTickScale);
      PutText(canvas, label, cv::Point(rect.x - 10 - size.width, y + size.height / 2), kTickScale,
              kTextColor);
    }
    for (const EventMarker& e : figure.events) {
      if (!std::isfinite(e.x) || e.x < xr.lo || e.x > xr.hi) continue;
      const double x = ToPixel(rect, xr, yr, e.x, 0).x;
      DrawDashed(canvas, {x, static_cast<double>(rect.y)}, {x, static_cast<double>(rect.y + rect.height)},
                 e.color, 2, 8.0, 6.0);
    }
    for (const ReferenceLine& r : panel.references) {
      if (!std::isfinite(r.y) || r.y < yr.lo || r.y > yr.hi) continue;
      const double y = ToPixel(rect, xr, yr, 0, r.y).y;
      DrawLine(canvas, {static_cast<double>(rect.x), y}, {static_cast<double>(rect.x + rect.width), y},
               r.color, 2, r.style);
      if (!r.label.empty()) {
        const cv::Size size = TextSize(r.label, kTickScale);
        const cv::Point origin(rect.x + 10, cvRound(y) - 7);
        FillBlended(canvas, cv::Rect(origin.x - 3, origin.y - size.height - 3, size.width + 6, size.height + 7),
                    kWhite, 0.8);
        PutText(canvas, r.label, origin, kTickScale, r.color);
      }
    }
    for (const Series& s : panel.series) DrawSeries(canvas, rect, xr, yr, s);
    cv::rectangle(canvas, rect, kAxisColor, 1);
    DrawLegend(canvas, rect, xr, yr, panel);
    PutVerticalText(canvas, panel.y_label, cv::Point(26, rect.y + rect.height / 2), kLabelScale);

    const bool bottom = i == panels - 1;
    for (const double t : x_ticks) {
      const int x = cvRound(ToPixel(rect, xr, yr, t, 0).x);
      cv::line(canvas, cv::Point(x, rect.y + rect.height), cv::Point(x, rect.y + rect.height + 6),
               kAxisColor, 1);
      if (!bottom) continue;
      const std::string label = FormatTick(t, x_step);
      const cv::Size size = TextSize(label, kTickScale);
      PutText(canvas, label, cv::Point(x - size.width / 2, rect.y + rect.height + 12 + size.height),
              kTickScale, kTextColor);
    }
    if (i == 0) DrawEventLabels(canvas, rect, xr, figure.events);
    if (bottom) {
      const cv::Size size = TextSize(figure.x_label, kLabelScale);
      PutText(canvas, figure.x_label,
              cv::Point(rect.x + (rect.width - size.width) / 2, rect.y + rect.height + 64), kLabelScale,
              kTextColor);
    }
  }
  return canvas;
}

// OpenCV's encoder (libpng, zlib level 6). The hand-written one it replaced was 2.4x faster
// (24 vs 59 ms a figure, bench_plot), but a run writes three figures: 0.1 s of a 3.6 s run.
void WritePng(const std::string& path, const cv::Mat& image) {
  bool written = false;
  try {
    written = cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 6});
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write PNG: " + e.what());
  }
  if (!written) throw std::runtime_error(path + ": cannot write PNG (is the directory there?)");
}

}  // namespace pointguard::app
