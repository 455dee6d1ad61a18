#pragma once
// Multi-panel time-series figures drawn with OpenCV into a PNG (no Python, no GUI).
//
//   Figure figure{.title = "Fig. 7", .x_label = "t [s]"};
//   Panel& d = figure.panels.emplace_back(Panel{.y_label = "d [mm]"});
//   d.series.push_back({.label = "d", .x = t_s, .y = d_mm, .color = kBlue});
//   d.references.push_back({.y = 40.0, .label = "d_a", .color = kOrange});
//   figure.events.push_back({.x = 1.25, .label = "chest / thigh_r"});
//   WritePng("fig7.png", RenderFigure(figure));
//
// Panels share the x axis and are stacked top to bottom; each has its own y axis with
// "nice" ticks (1, 2, 5 x 10^k), a grid, a y label, reference lines, shaded bands and a
// legend. Events are vertical markers through every panel, labelled above the top one.
// Non-finite samples break a series' line instead of being drawn.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace pointguard::app {

// Colours (BGR), a colour-blind-safe set (Okabe-Ito).
inline const cv::Scalar kBlack{0, 0, 0};
inline const cv::Scalar kBlue{178, 114, 0};
inline const cv::Scalar kOrange{0, 159, 230};
inline const cv::Scalar kGreen{115, 158, 0};
inline const cv::Scalar kVermillion{0, 94, 213};
inline const cv::Scalar kPurple{167, 121, 204};
inline const cv::Scalar kSkyBlue{233, 180, 86};
inline const cv::Scalar kGrey{120, 120, 120};

enum class LineStyle { kSolid, kDashed };

struct Series {
  std::string label{};      // legend text; empty: not in the legend
  std::vector<double> x{};  // same length as y
  std::vector<double> y{};
  cv::Scalar color = kBlue;
  int thickness_px = 2;
  LineStyle style = LineStyle::kSolid;
};

struct ReferenceLine {  // horizontal, across the panel
  double y = 0.0;
  std::string label{};  // drawn at the line's right end
  cv::Scalar color = kGrey;
  LineStyle style = LineStyle::kDashed;
};

struct Band {  // a horizontal shaded region, e.g. a zone of the distance
  double y_low = 0.0;
  double y_high = 0.0;
  cv::Scalar color = kGrey;
  double opacity = 0.12;  // in [0, 1]
};

struct Panel {
  std::string y_label{};
  std::vector<Series> series{};
  std::vector<ReferenceLine> references{};
  std::vector<Band> bands{};
  std::optional<double> y_min{};  // fixed limits; otherwise from the data and references
  std::optional<double> y_max{};
};

struct EventMarker {  // vertical, through every panel
  double x = 0.0;
  std::string label{};  // empty: an unlabelled marker
  cv::Scalar color = kPurple;
};

struct Figure {
  std::string title{};
  std::string x_label{};
  std::vector<Panel> panels{};
  std::vector<EventMarker> events{};
  std::optional<double> x_min{};  // fixed limits; otherwise the data's extent
  std::optional<double> x_max{};
  int width_px = 1600;
  int panel_height_px = 360;
};

// Renders the figure on white, 8-bit BGR, width_px wide. Throws std::invalid_argument for a
// figure without panels or a series whose x and y lengths differ.
cv::Mat RenderFigure(const Figure& figure);

// Writes a PNG; throws std::runtime_error naming the path when it cannot be written.
void WritePng(const std::string& path, const cv::Mat& image);

// A polyline in fixed-point pixels (`subpixel_bits` fractional bits) thinned for drawing: of
// each run of consecutive points in one pixel column it keeps the first, the lowest, the
// highest and the last, in their order, so the drawn line covers the same pixels. A 60 s log
// has 12000 points for ~1500 columns; drawing them all costs 3x more for the same picture.
void SimplifyPolylineForRaster(std::vector<cv::Point>& points, int subpixel_bits);

// Ticks at multiples of a 1, 2 or 5 x 10^k step covering [lo, hi], about `target` of them.
// Invariant: increasing, first <= lo, last >= hi, evenly spaced by the step.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// A tick label with just enough decimals for `step` ("0.25", "40", "1e-05").
std::string FormatTick(double value, double step);

}  // namespace pointguard::app
