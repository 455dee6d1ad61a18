#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/app/plot/figure.h"
#include "pointguard/app/plot/overlay.h"
#include "pointguard/app/plot/run_plots.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/summary.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

// A synthetic 6 s run at 200 Hz shaped like the paper's Fig. 7: the hands approach to 15 mm
// and leave again; the closest pair switches at 1.5 s and 3.5 s. d_a = 50 mm in summary.json.
void WriteSyntheticRun(const std::string& dir, bool with_summary = true) {
  constexpr double kDa = 0.05, kDb = 0.01, kGain = 400.0;
  CsvLogWriter log(dir + "/log.csv",
                   LogSchema({"t_ns", "tick", "d_m", "force_mps", "f_d", "zone", "closest_a", "closest_b",
                              "err_right_m", "err_left_m", "target_right_x", "true_right_x"}));
  for (int tick = 0; tick < 1200; ++tick) {
    const double t = tick * 0.005;
    const double d = 0.015 + 0.07 * std::pow(std::abs(t - 3.0) / 3.0, 1.5);
    LogRow* row = log.BeginRow();
    row->Set(0, std::int64_t{5'000'000} * tick);
    row->Set(1, tick);
    row->Set(2, d);
    row->Set(3, d < kDa ? kGain * (kDa - d) : 0.0);
    row->Set(4, std::clamp((kDa - d) / (kDa - kDb), 0.0, 1.0));
    row->Set(5, d < kDb ? "red" : d < kDa ? "yellow" : "green");
    row->Set(6, t < 1.5 ? "chest" : t < 3.5 ? "forearm_r" : "upper_arm_l");
    row->Set(7, t < 1.5 ? "thigh_r" : "forearm_l");
    row->Set(8, 0.2 * std::exp(-t));
    row->Set(9, 0.15 * std::exp(-0.5 * t));
    if (tick % 40 < 30) row->Set(10, 0.3 + 0.1 * std::sin(t) + 0.003);  // gaps: target lost
    row->Set(11, 0.3 + 0.1 * std::sin(t));
    log.CommitRow();
  }
  if (with_summary) WriteJsonFile(dir + "/summary.json", {{"params", {{"d_a", kDa}, {"d_b", kDb}}}});
}

// Rows of the image that contain a pixel within `tolerance` of `color` (anti-aliased lines
// reach the exact colour at their centre).
std::vector<int> RowsWithColor(const cv::Mat& image, const cv::Scalar& color, int tolerance = 30) {
  std::vector<int> rows;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - color[0]) + std::abs(p[1] - color[1]) + std::abs(p[2] - color[2]) < tolerance) {
        rows.push_back(y);
        break;
      }
    }
  }
  return rows;
}

TEST(NiceTicks, CoverTheRangeWithRoundSteps) {
  EXPECT_EQ(NiceTicks(0.0, 1.0, 5), (std::vector<double>{0.0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_EQ(NiceTicks(-3.2, 41.0, 5), (std::vector<double>{-10.0, 0.0, 10.0, 20.0, 30.0, 40.0, 50.0}));
  for (const auto& [lo, hi] : {std::pair{0.0123, 0.0871}, std::pair{-1e5, 3e5}, std::pair{7.0, 7.5}}) {
    const std::vector<double> ticks = NiceTicks(lo, hi, 6);
    ASSERT_GE(ticks.size(), 3u);
    EXPECT_LE(ticks.front(), lo);
    EXPECT_GE(ticks.back(), hi);
    const double step = ticks[1] - ticks[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-6));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                std::abs(mantissa - 5) < 1e-6)
        << "step " << step << " is not 1, 2 or 5 x 10^k";
  }
  EXPECT_EQ(FormatTick(0.25, 0.05), "0.25");
  EXPECT_EQ(FormatTick(40.0, 10.0), "40");
  EXPECT_EQ(FormatTick(2e-5, 1e-5), "2e-05");
}

TEST(RunPlots, PairSwitchesAreFoundWhereTheUnorderedPairChanges) {
  const LogTable log = ParseCsvLog(
      "t_ns,closest_a,closest_b\n"
      "0,chest,thigh_r\n"
      "5000000,thigh_r,chest\n"  // same pair, other order: no switch
      "10000000,,\n"             // no pair this tick
      "15000000,forearm_r,forearm_l\n",
      "log.csv");
  const std::vector<PairSwitch> switches = FindPairSwitches(log);
  ASSERT_EQ(switches.size(), 1u);
  EXPECT_EQ(switches[0].row, 3u);
  EXPECT_DOUBLE_EQ(switches[0].t_s, 0.015);
  EXPECT_EQ(switches[0].from, "chest / thigh_r");
  EXPECT_EQ(switches[0].to, "forearm_l / forearm_r");
}

TEST(RunPlots, Fig7MarksOnlyTheSwitchesBelowDa) {
  pointguard::testing::ScratchDir dir;
  const LogTable log = ParseCsvLog(
      "t_ns,d_m,force_mps,f_d,closest_a,closest_b\n"
      "0,0.20,0,0,chest,thigh_r\n"
      "5000000,0.19,0,0,hand_r,hand_l\n"          // green zone: not marked
      "10000000,0.03,0.1,0.33,forearm_r,hand_l\n"  // yellow zone: marked
      "15000000,0.005,0.35,1,chest,hand_l\n",      // red zone: marked
      "log.csv");
  const Figure fig7 = Fig7Figure(log, RunPlotParams{}, "t");
  ASSERT_EQ(fig7.events.size(), 2u) << "the green-zone switch at 5 ms must not be marked";
  EXPECT_DOUBLE_EQ(fig7.events[0].x, 0.010);
  EXPECT_EQ(fig7.events[1].label, "chest / hand_l");
}

TEST(RunPlots, Fig7HasThreeFilledPanelsAndMarksThePairSwitches) {
  pointguard::testing::ScratchDir dir;
  WriteSyntheticRun(dir.path().string());
  const std::vector<std::string> written = PlotRun(dir.path().string());
  ASSERT_EQ(written.size(), 3u) << "fig7, hand_error and targets";
  for (const std::string& path : written) {
    EXPECT_GT(std::filesystem::file_size(path), 20'000u) << path << " looks empty";
  }
  const cv::Mat image = cv::imread(written[0]);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1600);
  EXPECT_GT(image.rows, 3 * 360);
  EXPECT_LT(image.rows, 3 * 360 + 400);

  // Each panel's series colour appears in its own third of the figure, top to bottom.
  const std::vector<int> force = RowsWithColor(image, kVermillion);
  const std::vector<int> distance = RowsWithColor(image, kBlue);
  const std::vector<int> blend = RowsWithColor(image, kGreen);
  ASSERT_GT(force.size(), 50u) << "the F curve must be drawn";
  ASSERT_GT(distance.size(), 50u) << "the d curve must be drawn";
  ASSERT_GT(blend.size(), 50u) << "the f(d) curve must be drawn";
  EXPECT_LT(force.back(), distance.front()) << "panel 1 (F) lies above panel 2 (d)";
  EXPECT_LT(distance.back(), blend.front()) << "panel 2 (d) lies above panel 3 (f(d))";
  EXPECT_GT(RowsWithColor(image, kOrange).size(), 3u) << "the d_a line and its label";
  EXPECT_GT(RowsWithColor(image, kPurple).size(), 3 * 360u / 2) << "dashed switch markers cross every panel";

  const LogTable log = ReadCsvLog(dir.File("log.csv"));
  const Figure fig7 = Fig7Figure(log, ReadRunPlotParams(dir.path().string()), "t");
  ASSERT_EQ(fig7.events.size(), 2u);
  EXPECT_DOUBLE_EQ(fig7.events[0].x, 1.5);
  EXPECT_EQ(fig7.events[1].label, "forearm_l / upper_arm_l");
  EXPECT_EQ(fig7.panels[1].references[0].y, 50.0) << "d_a read from summary.json, in mm";
}

TEST(RunPlots, DefaultsWithoutSummaryAndClearErrors) {
  pointguard::testing::ScratchDir dir;
  WriteSyntheticRun(dir.path().string(), /*with_summary=*/false);
  const RunPlotParams params = ReadRunPlotParams(dir.path().string());
  EXPECT_EQ(params.d_a_m, 0.04);
  EXPECT_EQ(params.d_b_m, 0.01);
  const std::string out = dir.File("custom.png");
  EXPECT_EQ(PlotRun(dir.path().string(), out).front(), out);
  EXPECT_TRUE(std::filesystem::exists(out));

  std::ofstream(dir.File("summary.json")) << R"({"params": {"d_a": "wide"}})";
  try {
    ReadRunPlotParams(dir.path().string());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("params.d_a: \"wide\" is not a number"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PlotRun(dir.File("no-such-run")), std::runtime_error);
  const LogTable no_force = ParseCsvLog("t_ns,tick,d_m\n0,0,0.1\n", "log.csv");
  EXPECT_THROW(Fig7Figure(no_force, params, "t"), std::runtime_error) << "force_mps is required";
}

TEST(Figure, RejectsEmptyFiguresAndMismatchedSeries) {
  EXPECT_THROW(RenderFigure(Figure{}), std::invalid_argument);
  Figure figure;
  figure.panels.push_back(Panel{.series = {Series{.x = {1, 2}, .y = {1}}}});
  EXPECT_THROW(RenderFigure(figure), std::invalid_argument);
}

TEST(Figure, ConstantAndNonFiniteSeriesStillRender) {
  Figure figure{.title = "flat"};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  figure.panels.push_back(Panel{.series = {Series{.x = {0, 1, 2, 3}, .y = {0, 0, 0, 0}}}});
  figure.panels.push_back(Panel{.series = {Series{.x = {0, 1, 2, 3}, .y = {nan, 1, nan, 2}}}});
  figure.panels.push_back(Panel{.series = {Series{.x = {nan}, .y = {nan}}}});
  const cv::Mat image = RenderFigure(figure);
  EXPECT_EQ(image.cols, figure.width_px);
  EXPECT_GT(RowsWithColor(image, kBlue).size(), 2u);
  EXPECT_THROW(WritePng("/nonexistent-dir/x.png", image), std::runtime_error);
}

// A 60 s log's worth of a noisy signal across a 1500 px plot: eight points a pixel column.
std::vector<cv::Point> DenseNoisyPolyline(int subpixel_bits) {
  std::vector<cv::Point> points;
  std::uint32_t state = 12345;
  const auto noise = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / static_cast<double>(1u << 24) - 0.5;
  };
  const double scale = 1 << subpixel_bits;
  for (int i = 0; i < 12000; ++i) {
    const double x = 5.0 + 1500.0 * i / 12000.0;
    const double y = 150.0 + 80.0 * std::sin(i / 900.0) + 20.0 * noise() + (i % 3000 == 0 ? 60.0 : 0.0);
    points.emplace_back(cvRound(x * scale), cvRound(y * scale));
  }
  return points;
}

TEST(Figure, SimplifiedPolylineKeepsEachColumnsEndsAndExtremesInOrder) {
  const std::vector<cv::Point> dense = DenseNoisyPolyline(4);
  std::vector<cv::Point> thin = dense;
  SimplifyPolylineForRaster(thin, 4);
  EXPECT_LT(thin.size(), dense.size() / 2);
  EXPECT_EQ(thin.front(), dense.front());
  EXPECT_EQ(thin.back(), dense.back());
  // A subsequence of the input: every kept point, in the input's order.
  std::size_t j = 0;
  for (const cv::Point& p : thin) {
    while (j < dense.size() && dense[j] != p) ++j;
    ASSERT_LT(j, dense.size()) << "a point that is not in the input, or out of order";
    ++j;
  }
  // Per column: the first, last, lowest and highest points survive; at most four do.
  std::map<int, std::vector<cv::Point>> before, after;
  for (const cv::Point& p : dense) before[p.x >> 4].push_back(p);
  for (const cv::Point& p : thin) after[p.x >> 4].push_back(p);
  ASSERT_EQ(before.size(), after.size());
  for (const auto& [column, points] : before) {
    const std::vector<cv::Point>& kept = after[column];
    EXPECT_LE(kept.size(), 4u);
    EXPECT_EQ(kept.front(), points.front());
    EXPECT_EQ(kept.back(), points.back());
    const auto by_y = [](const cv::Point& a, const cv::Point& b) { return a.y < b.y; };
    EXPECT_EQ(std::min_element(kept.begin(), kept.end(), by_y)->y, std::min_element(points.begin(), points.end(), by_y)->y);
    EXPECT_EQ(std::max_element(kept.begin(), kept.end(), by_y)->y, std::max_element(points.begin(), points.end(), by_y)->y);
  }
  std::vector<cv::Point> sparse = {{0, 0}, {16, 5}, {32, 9}};
  SimplifyPolylineForRaster(sparse, 4);
  EXPECT_EQ(sparse.size(), 3u) << "one point a column is left alone";
}

// Differential: the thinned line, drawn as the figures draw it, covers the same pixels as
// the full one; only anti-aliased edge shades may differ.
TEST(Figure, SimplifiedPolylineDrawsTheSamePictureAsTheFullOne) {
  const std::vector<cv::Point> dense = DenseNoisyPolyline(4);
  std::vector<cv::Point> thin = dense;
  SimplifyPolylineForRaster(thin, 4);
  for (const int thickness : {1, 2, 3}) {
    cv::Mat full(300, 1510, CV_8UC3, cv::Scalar::all(255)), fast = full.clone();
    cv::polylines(full, dense, false, kBlue, thickness, cv::LINE_AA, 4);
    cv::polylines(fast, thin, false, kBlue, thickness, cv::LINE_AA, 4);
    cv::Mat full_grey, fast_grey, difference;
    cv::cvtColor(full, full_grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(fast, fast_grey, cv::COLOR_BGR2GRAY);
    const int drawn = cv::countNonZero(full_grey < 200);
    cv::absdiff(full_grey, fast_grey, difference);
    const int changed = cv::countNonZero(difference > 64);
    const int covered_both = cv::countNonZero((full_grey < 128) & (fast_grey < 128));
    SCOPED_TRACE("thickness " + std::to_string(thickness));
    EXPECT_LT(changed, drawn / 50) << changed << " of " << drawn << " line pixels changed by more than 64 levels";
    EXPECT_GT(covered_both, 0.97 * cv::countNonZero(full_grey < 128)) << "dark pixels kept";
  }
}

TEST(Overlay, SideBySideKeepsBothImagesAndScalesTheRightOne) {
  const cv::Mat left(100, 160, CV_8UC1, cv::Scalar(50));
  const cv::Mat right(50, 80, CV_8UC3, cv::Scalar(0, 0, 200));
  const cv::Mat both = SideBySide(left, right);
  EXPECT_EQ(both.size(), cv::Size(320, 100)) << "right scaled to the left's height";
  EXPECT_EQ(both.type(), CV_8UC3);
  EXPECT_EQ(both.at<cv::Vec3b>(50, 80), cv::Vec3b(50, 50, 50));
  EXPECT_EQ(both.at<cv::Vec3b>(50, 240), cv::Vec3b(0, 0, 200));
  EXPECT_EQ(RightImageOffset(left).x, 160.0);
}

TEST(Overlay, DrawsPolylinesPointsAndLabelsAndSkipsNonFinitePoints) {
  cv::Mat image(100, 200, CV_8UC3, cv::Scalar::all(0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DrawPolyline(image, {{10, 10}, {190, 10}, {nan, 50}, {190, 90}}, kOrange, 3);
  DrawPolyline(image, {{20, 30}, {60, 30}, {60, 70}, {20, 70}}, kGreen, 2, /*closed=*/true);
  DrawPoints(image, {{150, 50}, {nan, nan}, {1e12, 5}}, kSkyBlue, 5);
  DrawLabel(image, "tag 3", {100, 60});
  EXPECT_EQ(image.at<cv::Vec3b>(10, 100), cv::Vec3b(0, 159, 230)) << "the first segment";
  EXPECT_EQ(image.at<cv::Vec3b>(50, 190), cv::Vec3b(0, 0, 0)) << "segments to a NaN point are left out";
  EXPECT_EQ(image.at<cv::Vec3b>(50, 20), cv::Vec3b(115, 158, 0)) << "the closing segment";
  EXPECT_EQ(image.at<cv::Vec3b>(50, 150), cv::Vec3b(233, 180, 86)) << "a point";
  cv::Mat label_region = image(cv::Rect(100, 60, 50, 20));
  EXPECT_GT(cv::countNonZero(label_region.reshape(1)), 20) << "label text drawn";
}

}  // namespace
}  // namespace pointguard::app
