#include "run_summary.h"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "pointguard/app/record/summary.h"
#include "pointguard/app/scenario_report.h"

namespace pointguard::app {
namespace {

using control::kNumHands;

nlohmann::json RunBlock(const RunSetup& s) {
  nlohmann::json run = {{"kind", "run"},
                        {"source", SourceKindName(s.options.source)},
                        {"input", s.options.input},
                        {"realtime", s.realtime},
                        {"model", s.options.model},
                        {"config_file", s.options.config_file},
                        {"config_text", s.config_text},
                        {"calibration", s.options.calibration},
                        {"targets", s.options.targets},
                        {"start_ns", s.start_ns}};
  if (s.options.duration_s) run["duration_s"] = *s.options.duration_s;
  // Replay from another working directory finds the dataset by its absolute path.
  if (s.options.source == SourceKind::kDataset) {
    run["input_absolute"] = std::filesystem::absolute(s.options.input).lexically_normal().string();
  }
  run["occlusion_avoidance"] = s.config.sim.occlusion_avoidance;
  run["walk"] = s.config.sim.walk;
  run["has_truth"] = s.has_truth;
  if (const std::optional<Eigen::Vector3d> p_B = FixedCameraInB(s)) run["gaze_origin_B"] = {p_B->x(), p_B->y(), p_B->z()};
  return run;
}

// The mean of `sum` over `n` samples, null without samples.
nlohmann::json Mean(double sum, std::int64_t n) { return n > 0 ? nlohmann::json(sum / static_cast<double>(n)) : nlohmann::json(nullptr); }

// {right: {median, p95, ticks}, left: ...} in degrees; null quantiles without samples.
nlohmann::json PointingJson(const std::array<BinnedQuantiles, kNumHands>& urad) {
  nlohmann::json pointing = nlohmann::json::object();
  for (std::size_t h = 0; h < kNumHands; ++h) {
    const auto deg = [&](double q) {
      return urad[h].count() > 0 ? nlohmann::json(static_cast<double>(urad[h].Quantile(q)) / ClosedLoopMetrics::kUradPerRad * 180.0 / std::numbers::pi)
                                 : nlohmann::json(nullptr);
    };
    pointing[control::HandName(control::kHands[h])] = {{"median", deg(0.5)}, {"p95", deg(0.95)}, {"ticks", urad[h].count()}};
  }
  return pointing;
}

}  // namespace

nlohmann::json DriverJson(const LockstepResult& result) {
  return {{"wall_s", result.wall_s}, {"deadline_misses", 0}};  // lockstep: the simulated clock is never late
}

nlohmann::json DriverJson(const RealtimeResult& rt) {
  nlohmann::json summary;
  summary["wall_s"] = rt.wall_s;
  summary["loop"] = LoopStatsJson(rt.loop);
  summary["deadline_misses"] = rt.loop.deadline_misses;
  summary["miss_fraction"] = rt.loop.miss_fraction();
  summary["lateness_us"] = DurationsJsonUs(rt.loop.lateness);
  summary["realtime"] = RealtimeJson(rt.realtime);
  summary["frames_dropped_queue"] = rt.frames_dropped_queue;
  summary["handoffs_dropped"] = rt.handoffs_dropped;
  summary["max_handoff_gap_ticks"] = rt.max_handoff_gap_ticks;
  return summary;
}

void AddRunSummary(const RunSetup& s, const ClosedLoop& loop, const Recorder& rec, nlohmann::json& summary) {
  const ClosedLoopMetrics& m = loop.metrics();
  const robot_sim::LoopMetrics& lm = loop.loop_metrics();
  summary["run"] = RunBlock(s);
  const nlohmann::json perception = rec.PerceptionJson();
  for (const char* key : {"frames", "detection_rate", "tracking_rmse_m", "tracking_rmse_depth_ratio", "target_visible_fraction"}) {
    summary[key] = perception[key];
  }
  summary["perception"] = perception;
  summary["ticks"] = lm.ticks;
  summary["handoffs"] = m.handoffs;
  summary["min_distance_m"] = FiniteOrNull(lm.min_self_distance_m);
  summary["penetrations"] = lm.self_penetrations;
  summary["min_gaze_clearance_m"] = FiniteOrNull(lm.min_virtual_distance_m);
  summary["invalid_steps"] = lm.invalid_steps;
  summary["joint_limit_violations"] = lm.joint_limit_violations;
  summary["occlusion_state_changes"] = m.occlusion_state_changes;
  summary["occlusion_avoidance"] = s.config.sim.occlusion_avoidance;
  summary["lost_target_ticks"] = m.lost_ticks;
  summary["step_time_us"] = DurationsJsonUs(m.step_time);
  nlohmann::json err = nlohmann::json::object(), true_err = nlohmann::json::object();
  for (std::size_t h = 0; h < kNumHands; ++h) {
    const char* hand = control::HandName(control::kHands[h]);
    err[hand] = Mean(m.error_sum_m[h], m.error_ticks[h]);
    true_err[hand] = Mean(m.true_error_sum_m[h], m.true_error_ticks[h]);
  }
  summary["hand_target_error_mean_m"] = err;          // hand vs its goal (the tracked target)
  summary["hand_true_target_error_mean_m"] = true_err;  // hand vs the true target
  summary["pointing_error_deg"] = PointingJson(m.pointing_urad);            // at the shoulder, vs the tracked target
  summary["pointing_true_error_deg"] = PointingJson(m.true_pointing_urad);  // vs the true target
  const double wall_s = summary.at("wall_s").get<double>();
  const double run_s = 1e-9 * static_cast<double>(lm.ticks) * s.config.controller.dt * 1e9;
  summary["run_s"] = run_s;
  summary["real_time_factor"] = wall_s > 0 ? run_s / wall_s : 0.0;
  summary["video"] = {{"file", s.options.video ? "stereo.mp4" : ""}, {"codec", rec.video_codec()}, {"frames", rec.video_frames()}};
  summary["params"] = ControllerParamsJson(s.config.controller);
  summary["params"]["perception_rate_hz"] = s.config.perception_rate_hz;
  summary["params"]["perception_latency_s"] = s.config.perception_latency_s;
  summary["params"]["lost_policy"] = std::string(LostTargetPolicyName(s.config.lost_policy));
}

void PrintRunSummary(const nlohmann::json& s, std::ostream& out) {
  const auto num = [](const nlohmann::json& v, int precision = 4) {
    if (!v.is_number()) return std::string("-");
    std::ostringstream text;
    text << std::setprecision(precision) << v.get<double>();
    return text.str();
  };
  const auto hands = [&](const nlohmann::json& v, double scale, const char* unit) {
    return "right " + (v.contains("right") && v["right"].is_number() ? num(scale * v["right"].get<double>()) : std::string("-")) +
           unit + ", left " + (v.contains("left") && v["left"].is_number() ? num(scale * v["left"].get<double>()) : std::string("-")) + unit;
  };
  const auto pointing = [&](const nlohmann::json& v) {
    std::string text;
    for (const char* hand : {"right", "left"}) {
      text += std::string(text.empty() ? "" : ", ") + hand + " " + num(v[hand]["median"], 3) + " (" + num(v[hand]["p95"], 3) + ") deg";
    }
    return text;
  };
  const nlohmann::json& run = s["run"];
  out << "----------------------------------------------------------------------\n"
      << "pointguard run: " << run["source"].get<std::string>() << " '" << run["input"].get<std::string>() << "', "
      << (run["realtime"].get<bool>() ? "real time" : "lockstep") << (s["stopped_by_signal"].get<bool>() ? " (stopped by signal)" : "") << "\n"
      << "  time        " << num(s["run_s"]) << " s of run in " << num(s["wall_s"]) << " s wall (" << num(s["real_time_factor"], 3) << "x real time)\n"
      << "  perception  " << s["frames"] << " frames; detection rate " << hands(s["detection_rate"], 100, "%") << "\n"
      << "              tracking RMSE " << hands(s["tracking_rmse_m"], 1000, " mm") << "\n"
      << "  visibility  target_visible_fraction " << num(s["target_visible_fraction"]) << " (occlusion avoidance "
      << (s["occlusion_avoidance"].get<bool>() ? "on" : "off") << ", " << s["occlusion_state_changes"] << " capsule switches)\n"
      << "  control     " << s["ticks"] << " ticks; min distance " << num(s["min_distance_m"]) << " m; penetrations "
      << s["penetrations"] << "; joint-limit violations " << s["joint_limit_violations"] << "\n"
      << "              step " << num(s["step_time_us"]["median"]) << " us median, " << num(s["step_time_us"]["p99"]) << " us p99; deadline misses "
      << s["deadline_misses"];
  if (s.contains("lateness_us")) out << " (" << num(100 * s["miss_fraction"].get<double>(), 3) << "%), wake-up lateness p99 " << num(s["lateness_us"]["p99"]) << " us";
  out << "\n  hand error  to goal " << hands(s["hand_target_error_mean_m"], 1000, " mm") << "; to true target "
      << hands(s["hand_true_target_error_mean_m"], 1000, " mm") << "\n"
      << "  pointing    at the shoulder, median (p95) vs " << (run["has_truth"].get<bool>() ? "true" : "tracked") << " target: "
      << pointing(s[run["has_truth"].get<bool>() ? "pointing_true_error_deg" : "pointing_error_deg"]) << "\n"
      << "  DDS         " << (s["dds"]["enabled"].get<bool>() ? s["dds"]["network"].get<std::string>() + ", " + std::to_string(s["dds"]["joint_states_written"].get<std::uint64_t>()) + " joint states written" : std::string("off")) << "\n"
      << "----------------------------------------------------------------------\n";
}

}  // namespace pointguard::app
