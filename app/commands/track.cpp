// `pointguard track --dataset DIR --out DIR`: stereo AprilTag perception alone on a dataset.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/pipeline/lost_target.h"
#include "pointguard/app/progress_bar.h"
#include "pointguard/perception/track_run.h"

namespace {

using pointguard::perception::TrackOptions;

struct TrackCommandOptions {
  TrackOptions run;
  std::string lost_policy = "hold_last";
  bool full_frame = false;
};

int RunTrackCommand(TrackCommandOptions& options) {
  namespace perception = pointguard::perception;
  // Checked, as `run` and control-node check it; tracking alone has no goals to apply it to.
  pointguard::app::ParseLostTargetPolicy(options.lost_policy);
  if (options.full_frame) options.run.settings.roi_tracking = false;
  std::optional<pointguard::app::ProgressBar> bar;
  const perception::TrackSummary summary = perception::RunTrack(
      options.run, std::cerr, [&bar](std::size_t done, std::size_t total) {
        if (!bar) bar.emplace("track", total);
        bar->Update(done);
      });
  if (bar) bar->Finish();
  std::printf("%s: %zu frames (%zu dropped), processing %.2f ms median, %.2f ms p99, %.1fx real time\n",
              options.run.out.string().c_str(), summary.frames, summary.dropped,
              summary.processing_ms_median, summary.processing_ms_p99, summary.real_time_factor);
  for (const perception::TargetTrackSummary& t : summary.targets) {
    std::printf("  target %d (%s hand): detection rate %.1f %%", t.id,
                std::string(pointguard::datasets::HandName(t.hand)).c_str(), 100 * t.detection_rate);
    if (t.rmse_m) std::printf(", RMSE %.2f mm, p95 %.2f mm", 1e3 * *t.rmse_m, 1e3 * *t.p95_m);
    if (t.coasting_rmse_m) {
      std::printf(" (%zu unseen frames coasting: RMSE %.2f mm)", t.coasting_rows,
                  1e3 * *t.coasting_rmse_m);
    }
    std::printf("\n");
  }
  // As `run`: a track that used no frame tracked nothing; its outputs stay for inspection.
  if (summary.frames == 0) {
    throw std::runtime_error(options.run.dataset.string() +
                             (summary.dropped == 0 ? std::string(": has no frames (cam0/data.csv lists none)")
                                                   : ": none of its " + std::to_string(summary.dropped) +
                                                         " frames could be used (the warnings above name each file and why)") +
                             "; outputs in " + options.run.out.string());
  }
  return 0;
}

const bool kTrackRegistered = pointguard::app::RegisterCommand(
    "track", "stereo AprilTag perception on a dataset: targets.csv and summary.json",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<TrackCommandOptions>();
      auto& detection = opts->run.settings.detection;
      auto& tracking = opts->run.settings.tracking;
      cmd.add_option("--dataset", opts->run.dataset, "ASL/EuRoC dataset (DIR or DIR/mav0) with targets0")
          ->required();
      cmd.add_option("--out", opts->run.out, "output directory (targets.csv, summary.json)")->required();
      cmd.add_flag("--full-frame", opts->full_frame,
                   "search whole images every frame (default: windows around tracked targets)");
      cmd.add_option("--full-frame-every", opts->run.settings.full_frame_every,
                     "frames between forced full-frame searches in ROI mode")
          ->capture_default_str();
      cmd.add_option("--decimate", detection.detector.quad_decimate, "libapriltag quad_decimate")
          ->capture_default_str();
      cmd.add_option("--min-margin", detection.min_decision_margin,
                     "drop decodes with a smaller decision margin")
          ->capture_default_str();
      cmd.add_option("--max-hamming", detection.max_hamming, "drop decodes with more corrected bits (0..3)")
          ->capture_default_str();
      cmd.add_option("--max-depth", detection.max_depth_m, "reject targets further than this [m]")
          ->capture_default_str();
      cmd.add_flag("!--no-refine", detection.refinement.enabled,
                   "keep libapriltag's corners (no sub-pixel edge fit)");
      cmd.add_option("--lost-after", tracking.lost_after_s, "a target unseen this long is lost [s]")
          ->capture_default_str();
      cmd.add_option("--max-coast-sigma", tracking.max_coast_sigma_m,
                     "an unseen target whose predicted position sigma exceeds this is lost [m]")
          ->capture_default_str();
      cmd.add_option("--fine-bands", opts->run.settings.fine_search_bands,
                     "left-image bands searched at full resolution, one a frame, for a missed "
                     "target (0 = none)")
          ->capture_default_str();
      cmd.add_option("--lost-policy", opts->lost_policy,
                     "what the controller does with a lost target: hold_last or return_to_rest")
          ->capture_default_str();
      return [opts] { return RunTrackCommand(*opts); };
    });

}  // namespace
