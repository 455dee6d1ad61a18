#include "pointguard/app/plot/run_plots.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "pointguard/app/record/run_dir.h"
#include "pointguard/app/record/summary.h"

namespace pointguard::app {
namespace {

constexpr double kMmPerM = 1e3;
const cv::Scalar kDarkRed{40, 40, 190};  // d_b: the red zone's edge, apart from F's colour

std::vector<double> SecondsFromStart(const LogTable& log) {
  const std::vector<std::int64_t> t_ns = log.Int64s("t_ns");
  std::vector<double> t_s(t_ns.size());
  for (std::size_t i = 0; i < t_ns.size(); ++i) {
    t_s[i] = static_cast<double>(t_ns[i] - t_ns.front()) * 1e-9;  // exact differences first
  }
  return t_s;
}

std::vector<double> Scaled(std::vector<double> values, double factor) {
  for (double& v : values) v *= factor;
  return values;
}

std::string PairName(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return {};
  return a < b ? a + " / " + b : b + " / " + a;
}

std::string FormatMm(double m) {
  char text[32];
  std::snprintf(text, sizeof text, "%g mm", m * kMmPerM);
  return text;
}

}  // namespace

RunPlotParams ReadRunPlotParams(const std::string& run_dir) {
  RunPlotParams params;
  const std::string path = (std::filesystem::path(run_dir) / "summary.json").string();
  if (!std::filesystem::exists(path)) return params;
  const nlohmann::json summary = ReadJsonFile(path);
  const auto it = summary.find("params");
  if (it == summary.end()) return params;
  for (const auto& [field, target] : {std::pair{"d_a", &params.d_a_m}, std::pair{"d_b", &params.d_b_m}}) {
    const auto value = it->find(field);
    if (value == it->end()) continue;
    if (!value->is_number()) {
      throw std::runtime_error(path + ": params." + field + ": " + value->dump() + " is not a number");
    }
    *target = value->get<double>();
  }
  return params;
}

std::vector<PairSwitch> FindPairSwitches(const LogTable& log) {
  const std::vector<std::string> a = log.Texts("closest_a");
  const std::vector<std::string> b = log.Texts("closest_b");
  const std::vector<double> t_s = SecondsFromStart(log);
  std::vector<PairSwitch> switches;
  std::string previous;
  for (std::size_t row = 0; row < a.size(); ++row) {
    const std::string pair = PairName(a[row], b[row]);
    if (pair.empty()) continue;  // no pair this tick: the next pair is compared with the last one
    if (!previous.empty() && pair != previous) switches.push_back({row, t_s[row], previous, pair});
    previous = pair;
  }
  return switches;
}

Figure Fig7Figure(const LogTable& log, const RunPlotParams& params, const std::string& title) {
  const std::vector<double> t_s = SecondsFromStart(log);
  Figure figure{.title = title, .x_label = "t [s]"};

  Panel force{.y_label = "F [m/s]"};
  force.series.push_back({.label = "virtual force F", .x = t_s, .y = log.Doubles("force_mps"),
                          .color = kVermillion});
  force.references.push_back({.y = 0.0, .color = kGrey, .style = LineStyle::kSolid});
  figure.panels.push_back(std::move(force));

  Panel distance{.y_label = "d [mm]"};
  distance.series.push_back({.label = "closest distance d", .x = t_s,
                             .y = Scaled(log.Doubles("d_m"), kMmPerM), .color = kBlue});
  const double d_a = params.d_a_m * kMmPerM, d_b = params.d_b_m * kMmPerM;
  distance.bands.push_back({.y_low = d_b, .y_high = d_a, .color = cv::Scalar(0, 200, 240), .opacity = 0.14});
  distance.bands.push_back({.y_low = -1e9, .y_high = d_b, .color = cv::Scalar(60, 60, 230), .opacity = 0.10});
  distance.references.push_back({.y = d_a, .label = "d_a = " + FormatMm(params.d_a_m), .color = kOrange});
  distance.references.push_back({.y = d_b, .label = "d_b = " + FormatMm(params.d_b_m), .color = kDarkRed});
  distance.references.push_back({.y = 0.0, .color = kGrey, .style = LineStyle::kSolid});
  figure.panels.push_back(std::move(distance));

  Panel blend{.y_label = "f(d)", .y_min = -0.05, .y_max = 1.05};
  blend.series.push_back({.label = "blending f(d)", .x = t_s, .y = log.Doubles("f_d"), .color = kGreen});
  figure.panels.push_back(std::move(blend));

  // Only switches in the yellow or red zone change what avoidance does; the closest pair of
  // a green-zone tick has no effect, so marking it would only clutter the figure.
  if (log.HasColumn("closest_a") && log.HasColumn("closest_b")) {
    const std::vector<double> d_m = log.Doubles("d_m");
    for (const PairSwitch& s : FindPairSwitches(log)) {
      if (d_m[s.row] < params.d_a_m) figure.events.push_back({.x = s.t_s, .label = s.to});
    }
  }
  return figure;
}

std::optional<Figure> HandErrorFigure(const LogTable& log, const std::string& title) {
  if (!log.HasColumn("err_right_m") && !log.HasColumn("err_left_m")) return std::nullopt;
  const std::vector<double> t_s = SecondsFromStart(log);
  Figure figure{.title = title, .x_label = "t [s]"};
  Panel panel{.y_label = "hand-goal error [mm]"};
  if (log.HasColumn("err_right_m")) {
    panel.series.push_back({.label = "right hand", .x = t_s,
                            .y = Scaled(log.Doubles("err_right_m"), kMmPerM), .color = kBlue});
  }
  if (log.HasColumn("err_left_m")) {
    panel.series.push_back({.label = "left hand", .x = t_s,
                            .y = Scaled(log.Doubles("err_left_m"), kMmPerM), .color = kOrange});
  }
  panel.references.push_back({.y = 0.0, .color = kGrey, .style = LineStyle::kSolid});
  figure.panels.push_back(std::move(panel));
  // The pointing error at the shoulder, against the true targets when the log has them.
  const bool truth = log.HasColumn("point_true_right_deg") || log.HasColumn("point_true_left_deg");
  const std::string prefix = truth ? "point_true_" : "point_";
  Panel pointing{.y_label = std::string("pointing error vs ") + (truth ? "true" : "tracked") + " target [deg]"};
  for (const auto& [hand, color] : {std::pair{"right", kBlue}, std::pair{"left", kOrange}}) {
    const std::string column = prefix + hand + "_deg";
    if (log.HasColumn(column)) pointing.series.push_back({.label = std::string(hand) + " hand", .x = t_s, .y = log.Doubles(column), .color = color});
  }
  if (!pointing.series.empty()) {
    pointing.references.push_back({.y = 0.0, .color = kGrey, .style = LineStyle::kSolid});
    figure.panels.push_back(std::move(pointing));
  }
  return figure;
}

std::optional<Figure> TargetsFigure(const LogTable& log, const std::string& title) {
  std::vector<std::string> suffixes;
  for (const std::string& column : log.columns()) {
    if (column.rfind("target_", 0) == 0 && log.HasColumn("true_" + column.substr(7))) {
      suffixes.push_back(column.substr(7));
    }
  }
  if (suffixes.empty()) return std::nullopt;
  const std::vector<double> t_s = SecondsFromStart(log);
  Figure figure{.title = title, .x_label = "t [s]", .panel_height_px = 220};
  for (const std::string& suffix : suffixes) {
    Panel panel{.y_label = suffix + " [m]"};
    panel.series.push_back({.label = "true", .x = t_s, .y = log.Doubles("true_" + suffix),
                            .color = kBlack, .thickness_px = 2, .style = LineStyle::kDashed});
    panel.series.push_back({.label = "tracked", .x = t_s, .y = log.Doubles("target_" + suffix),
                            .color = kBlue});
    figure.panels.push_back(std::move(panel));
  }
  return figure;
}

std::vector<std::string> PlotRun(const std::string& run_dir, const std::string& fig7_png) {
  const std::filesystem::path dir(run_dir);
  if (!std::filesystem::is_directory(dir)) {
    throw std::runtime_error(run_dir + ": not a run directory (it does not exist)");
  }
  RequireRunLog(dir, "plot");
  const LogTable log = ReadCsvLog((dir / "log.csv").string());
  if (log.rows() == 0) throw std::runtime_error(log.source() + ": the log has no rows to plot");
  // Empty panels with exit 0 said nothing was wrong.
  bool any_finite = false;
  for (const char* column : {"force_mps", "d_m", "f_d"}) {
    for (const double v : log.Doubles(column)) any_finite = any_finite || std::isfinite(v);
  }
  if (!any_finite) {
    throw std::runtime_error(log.source() + ": force_mps, d_m and f_d hold no finite value in its " +
                             std::to_string(log.rows()) + " rows: nothing to plot");
  }
  const RunPlotParams params = ReadRunPlotParams(run_dir);
  std::filesystem::path normal = std::filesystem::absolute(dir).lexically_normal();
  if (normal.filename().empty()) normal = normal.parent_path();  // "out/" names "out"
  const std::string run_name = normal.filename().string();
  const std::filesystem::path fig7 = fig7_png.empty() ? dir / "fig7.png" : std::filesystem::path(fig7_png);
  const std::filesystem::path out_dir = fig7.parent_path();
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);

  std::vector<std::string> written;
  WritePng(fig7.string(),
           RenderFigure(Fig7Figure(log, params, "Virtual force, closest distance and blending (" + run_name + ")")));
  written.push_back(fig7.string());
  if (auto figure = HandErrorFigure(log, "Hand-goal and pointing error (" + run_name + ")")) {
    written.push_back((out_dir / "hand_error.png").string());
    WritePng(written.back(), RenderFigure(*figure));
  }
  if (auto figure = TargetsFigure(log, "Tracked and true targets (" + run_name + ")")) {
    written.push_back((out_dir / "targets.png").string());
    WritePng(written.back(), RenderFigure(*figure));
  }
  return written;
}

}  // namespace pointguard::app
