#include "pointguard/app/pipeline/demo.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>
#include <vector>

#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/record/replay.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/app/view/run_view.h"

namespace pointguard::app {
namespace {

double MeanOfHands(const nlohmann::json& v) {
  double sum = 0;
  int n = 0;
  for (const char* hand : {"right", "left"}) {
    if (v.contains(hand) && v[hand].is_number()) {
      sum += v[hand].get<double>();
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

// The worse hand's value, or +inf when a hand has none.
double WorstOfHands(const nlohmann::json& v) {
  double worst = 0;
  for (const char* hand : {"right", "left"}) {
    if (!v.contains(hand) || !v[hand].is_number()) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, v[hand].get<double>());
  }
  return worst;
}

nlohmann::json Side(const nlohmann::json& run) {
  return {{"target_visible_fraction", run["target_visible_fraction"]},
          {"visible_fraction", run["perception"]["visible_fraction"]},
          {"hidden_by_robot_frames", {run["perception"]["targets"][0]["hidden_by_robot_frames"],
                                      run["perception"]["targets"][1]["hidden_by_robot_frames"]}},
          {"detection_rate", run["detection_rate"]},
          {"lost_target_ticks", run["lost_target_ticks"]},
          {"hand_true_target_error_mean_m", run["hand_true_target_error_mean_m"]},
          {"pointing_true_error_deg", run["pointing_true_error_deg"]},
          {"penetrations", run["penetrations"]},
          {"min_distance_m", run["min_distance_m"]},
          {"min_gaze_clearance_m", run["min_gaze_clearance_m"]}};
}

// [deg] the demo's bound on each hand's median pointing error against the true target.
constexpr double kPointingMedianBoundDeg = 5.0;

// The worse hand's median pointing error against the true target, +inf when a hand has none.
double WorstPointingMedianDeg(const nlohmann::json& run) {
  nlohmann::json medians = nlohmann::json::object();
  for (const char* hand : {"right", "left"}) medians[hand] = run["pointing_true_error_deg"][hand]["median"];
  return WorstOfHands(medians);
}

std::string Percent(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  std::ostringstream text;
  text << std::fixed << std::setprecision(1) << 100 * v.get<double>() << "%";
  return text.str();
}

}  // namespace

int RunClosedLoopDemo(const DemoOptions& options, std::ostream& console) {
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  RunOptions on;
  on.source = SourceKind::kSim;
  on.input = "arc";
  on.out = options.out;
  on.duration_s = options.duration_s;
  on.video_codec = VideoCodec::kH264;  // the demo's video is for sharing: it must play in a browser
  on.occlusion_avoidance = true;
  on.no_dds = !options.dds;
  console << "demo: experiment 6, vision in the loop: two tags on counter-clockwise arcs, occlusion avoidance on\n";
  const nlohmann::json main = RunPipeline(on, console);
  PrintRunSummary(main, console);
  view::ViewOptions view_options;
  view_options.run_dir = options.out;
  const view::ViewReport page = view::WriteRunView(view_options);

  nlohmann::json demo;
  demo["occlusion_avoidance_on"] = Side(main);
  const double rmse_ratio = WorstOfHands(main["tracking_rmse_depth_ratio"]);
  demo["tracking_rmse_depth_ratio_bound"] = kCleanTrackingRmseDepthRatio;
  demo["pointing_median_bound_deg"] = kPointingMedianBoundDeg;
  struct Check {
    const char* what;
    bool ok;
  };
  std::vector<Check> checks = {
      {"0 penetrations", main["penetrations"].get<std::int64_t>() == 0},
      {"100% target visibility with occlusion avoidance", main["target_visible_fraction"].is_number() &&
                                                              main["target_visible_fraction"].get<double>() == 1.0},
      {"tracking RMSE <= 0.2% of depth", rmse_ratio <= kCleanTrackingRmseDepthRatio},
      {"median pointing error <= 5 degrees", WorstPointingMedianDeg(main) <= kPointingMedianBoundDeg}};

  if (options.compare && !StopRequested()) {
    RunOptions off = on;
    off.out = (fs::path(options.out) / "occlusion_off").string();
    off.occlusion_avoidance = false;
    off.no_dds = true;
    off.video = false;
    std::ostringstream quiet;
    console << "demo: the same scenario without occlusion avoidance -> " << off.out << "\n";
    const nlohmann::json without = RunPipeline(off, quiet);
    const double error_on = MeanOfHands(main["hand_true_target_error_mean_m"]);
    const double error_off = MeanOfHands(without["hand_true_target_error_mean_m"]);
    demo["occlusion_avoidance_off"] = Side(without);
    demo["hand_error_cost_m"] = error_on - error_off;
    const bool lower = without["target_visible_fraction"].is_number() &&
                       without["target_visible_fraction"].get<double>() < main["target_visible_fraction"].get<double>();
    checks.push_back({"lower visibility without it", lower});
    const auto hidden = [](const nlohmann::json& run) {
      return run["perception"]["targets"][0]["hidden_by_robot_frames"].dump() + ", " +
             run["perception"]["targets"][1]["hidden_by_robot_frames"].dump();
    };
    const auto mm = [](double m) {
      std::ostringstream text;
      text << std::fixed << std::setprecision(1) << 1000 * m << " mm";
      return text.str();
    };
    const auto row = [&](const std::string& what, const std::string& a, const std::string& b) {
      console << "  " << std::left << std::setw(30) << what << std::right << std::setw(10) << a << std::setw(10) << b << "\n";
    };
    row("occlusion avoidance", "on", "off");
    row("target visible fraction", Percent(main["target_visible_fraction"]), Percent(without["target_visible_fraction"]));
    row("frames hidden (right, left)", hidden(main), hidden(without));
    row("ticks with a target lost", main["lost_target_ticks"].dump(), without["lost_target_ticks"].dump());
    row("mean |hand - true target|", mm(error_on), mm(error_off));
    const auto deg = [](double value) {
      std::ostringstream text;
      text << std::fixed << std::setprecision(2) << value << " deg";
      return text.str();
    };
    row("median pointing error, worse hand", deg(WorstPointingMedianDeg(main)), deg(WorstPointingMedianDeg(without)));
    console << "  cost of occlusion avoidance in hand-target error: " << mm(error_on - error_off) << "\n";
  }
  if (options.check_replay && !StopRequested()) {
    ReplayOptions replay;
    replay.run_dir = options.out;
    replay.check = true;
    replay.out_dir = (fs::path(options.out) / "replay").string();
    console << "demo: replay --check of the run (lockstep, bit for bit):\n  ";
    const int code = RunReplay(replay, console);
    demo["replay_identical"] = code == 0;
    checks.push_back({"bit-identical replay", code == 0});
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  demo["wall_s"] = wall_s;
  bool ok = true;
  std::string failed;
  for (const Check& c : checks) {
    demo["checks"][c.what] = c.ok;
    ok = ok && c.ok;
    if (!c.ok) failed += std::string(failed.empty() ? "" : ", ") + c.what;
  }
  WriteJsonFile((fs::path(options.out) / "demo.json").string(), demo);
  console << std::setprecision(3) << "demo: " << (ok ? "PASS" : "FAIL (" + failed + ")") << " in " << wall_s << " s: ";
  for (std::size_t i = 0; i < checks.size(); ++i) console << (i ? ", " : "") << checks[i].what;
  console << "\n  " << options.out << "/stereo.mp4, fig7.png, targets.png, hand_error.png, summary.json, demo.json\n";
  console << "  " << page.path.string() << ": the run in 3-D, open it in a browser\n";
  return ok ? 0 : 1;
}

}  // namespace pointguard::app
