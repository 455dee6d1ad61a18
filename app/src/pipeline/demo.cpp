#include "pointguard/app/pipeline/demo.h"

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/record/replay.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/runtime/stop_signal.h"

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

}  // namespace

int RunClosedLoopDemo(const DemoOptions& options, std::ostream& console) {
  namespace fs = std::filesystem;
  RunOptions on;
  on.source = SourceKind::kSim;
  on.input = "arc";
  on.out = options.out;
  on.duration_s = options.duration_s;
  on.occlusion_avoidance = true;
  on.no_dds = !options.dds;
  console << "demo: experiment 6, vision in the loop: two tags on counter-clockwise arcs, occlusion avoidance on\n";
  const nlohmann::json main = RunPipeline(on, console);
  PrintRunSummary(main, console);

  nlohmann::json demo;
  demo["occlusion_avoidance_on"] = {{"target_visible_fraction", main["target_visible_fraction"]},
                                    {"hand_true_target_error_mean_m", main["hand_true_target_error_mean_m"]},
                                    {"penetrations", main["penetrations"]}, {"min_distance_m", main["min_distance_m"]}};
  bool ok = main["penetrations"].get<std::int64_t>() == 0 && main["target_visible_fraction"].is_number() &&
            main["target_visible_fraction"].get<double>() == 1.0;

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
    demo["occlusion_avoidance_off"] = {{"target_visible_fraction", without["target_visible_fraction"]},
                                       {"hand_true_target_error_mean_m", without["hand_true_target_error_mean_m"]},
                                       {"penetrations", without["penetrations"]}, {"min_distance_m", without["min_distance_m"]}};
    demo["hand_error_cost_m"] = error_on - error_off;
    console << std::setprecision(4) << "  visible fraction: on " << main["target_visible_fraction"] << ", off "
            << without["target_visible_fraction"] << "; mean hand-target error: on " << 1000 * error_on << " mm, off "
            << 1000 * error_off << " mm (cost " << 1000 * (error_on - error_off) << " mm)\n";
  }
  if (options.check_replay && !StopRequested()) {
    ReplayOptions replay;
    replay.run_dir = options.out;
    replay.check = true;
    replay.out_dir = (fs::path(options.out) / "replay").string();
    console << "demo: replay --check of the run (lockstep, bit for bit):\n  ";
    const int code = RunReplay(replay, console);
    demo["replay_identical"] = code == 0;
    ok = ok && code == 0;
  }
  WriteJsonFile((fs::path(options.out) / "demo.json").string(), demo);
  console << "demo: " << (ok ? "PASS" : "FAIL") << " (0 penetrations, 100% target visibility, bit-identical replay); "
          << options.out << "/stereo.mp4, fig7.png, targets.png, hand_error.png, demo.json\n";
  return ok ? 0 : 1;
}

}  // namespace pointguard::app
