#pragma once
// The plots of a run directory (log.csv + summary.json), as in the paper's Fig. 7.
//
// log.csv columns read (written by the controller's recorder; one row per tick):
//   t_ns      int64 [ns]  tick time
//   tick      int64       tick index
//   d_m       [m]         distance of the closest segment pair
//   force_mps [m/s]       virtual force F = k (d_a - d) of collision avoidance (Eq. 3), a
//                         separation speed at the velocity level
//   f_d       [1]         blending coefficient f(d) in [0, 1] (Eq. 14)
//   zone      text/int    zone of d (not needed by the plots)
//   closest_a, closest_b  text: segment names of the closest pair (optional: pair switches)
// Optional:
//   err_right_m, err_left_m  [m]  hand-goal errors         -> hand_error.png
//   point_[true_]right_deg, point_[true_]left_deg  [deg]  pointing errors -> hand_error.png
//   target_<s>, true_<s>     [m]  tracked and true targets -> targets.png (one panel per <s>)
// summary.json: "params": {"d_a": .., "d_b": ..} [m]; 0.04 and 0.01 when absent.
#include <optional>
#include <string>
#include <vector>

#include "pointguard/app/plot/figure.h"
#include "pointguard/app/record/csv_reader.h"

namespace pointguard::app {

struct RunPlotParams {
  double d_a_m = 0.04;  // [m] collision avoidance starts (yellow zone)
  double d_b_m = 0.01;  // [m] collision avoidance alone (red zone)
};

// Reads RUN_DIR/summary.json's params when the file exists; throws std::runtime_error
// naming the file and field for a corrupt file or a non-numeric d_a/d_b.
RunPlotParams ReadRunPlotParams(const std::string& run_dir);

// A change of the closest pair between consecutive ticks (both with a pair). The pair is
// unordered: (a, b) and (b, a) are the same pair.
struct PairSwitch {
  std::size_t row = 0;  // first row with the new pair
  double t_s = 0.0;     // [s] from the first row
  std::string from{};     // "a / b"
  std::string to{};
};
std::vector<PairSwitch> FindPairSwitches(const LogTable& log);

// Fig. 7: F over time; d with d_a, d_b and the zones; f(d); the closest-pair switches that
// happen below d_a marked.
// Throws std::runtime_error naming the file when t_ns, d_m, force_mps or f_d is missing.
Figure Fig7Figure(const LogTable& log, const RunPlotParams& params, const std::string& title);
// nullopt when the log has no err_right_m / err_left_m (resp. no target_<s>/true_<s> pair).
std::optional<Figure> HandErrorFigure(const LogTable& log, const std::string& title);
std::optional<Figure> TargetsFigure(const LogTable& log, const std::string& title);

// Draws every plot the run's log supports: Fig. 7 to `fig7_png` (default RUN_DIR/fig7.png),
// hand_error.png and targets.png beside it. Returns the paths written.
std::vector<std::string> PlotRun(const std::string& run_dir, const std::string& fig7_png = "");

}  // namespace pointguard::app
