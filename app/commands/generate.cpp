// `pointguard generate SCENARIO --out DATASET`: a synthetic stereo dataset with ground truth.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/app/progress_bar.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/robot_sim/target_motion.h"

namespace {

using pointguard::app::GenerateOptions;

int RunGenerate(const GenerateOptions& options) {
  // A Ctrl-C ends the dataset after its last whole frame instead of killing it mid-row.
  const pointguard::app::ScopedStopHandlers stop_handlers;
  std::optional<pointguard::app::ProgressBar> bar;
  const pointguard::app::GenerateReport report = pointguard::app::GenerateDataset(
      options, [&bar](std::size_t done, std::size_t total) {
        if (!bar) bar.emplace("generate", total);
        bar->Update(done);
      });
  if (bar) bar->Finish();
  const double frames = static_cast<double>(report.frames);
  // Processor time too: on a busy machine the wall clock measures the other processes.
  std::printf("%s: %zu stereo frames in %.2f s, %.2f s CPU (%.1f frames/s; per frame: render %.1f ms, "
              "write %.1f ms)\n",
              options.out.string().c_str(), report.frames, report.seconds, report.cpu_seconds,
              frames / report.seconds, 1e3 * report.render_seconds / frames,
              1e3 * report.write_seconds / frames);
  if (report.stopped_by_signal) {
    std::printf("%s: stopped by signal after %zu whole frames; the dataset holds them\n",
                options.out.string().c_str(), report.frames);
  }
  return 0;
}

const bool kGenerateRegistered = pointguard::app::RegisterCommand(
    "generate", "write a synthetic stereo dataset (ASL/EuRoC layout) with ground truth",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<GenerateOptions>();
      cmd.add_option("scenario", opts->scenario,
                     "target motion: arc (counter-clockwise arcs, paper Fig. 10), static, "
                     "random_walk, fast, occluded (a target passes behind the robot's hand), step_away "
                     "(a pair stepping away from 1 m to 3 m in 0.25 m steps)")
          ->required()
          ->check(CLI::IsMember(pointguard::robot_sim::TargetMotion::Names()));
      cmd.add_option("--out", opts->out, "dataset directory to write (mav0/ inside)")->required();
      CLI::Option* width = cmd.add_option("--width", opts->width_px, "image width [px]")->capture_default_str();
      CLI::Option* height = cmd.add_option("--height", opts->height_px, "image height [px]")->capture_default_str();
      cmd.add_option("--rig", opts->rig_dir,
                     "DIR with cam0/sensor.yaml and cam1/sensor.yaml (e.g. a EuRoC mav0/): their "
                     "intrinsics, distortion, resolution and baseline, mounted on the head")
          ->excludes(width)
          ->excludes(height);
      cmd.add_option("--rate", opts->rate_hz, "frame rate [Hz]")->capture_default_str();
      cmd.add_option("--duration", opts->duration_s, "length [s]")->capture_default_str();
      cmd.add_option("--seed", opts->seed, "seed of the random walk, textures and noise")
          ->capture_default_str();
      cmd.add_option("--noise", opts->noise_sigma,
                     "sensor noise standard deviation [grey levels] (0 = clean)")
          ->capture_default_str();
      cmd.add_option("--blur", opts->blur_sigma_px, "optical blur sigma [px] (0 = sharp)")
          ->capture_default_str();
      cmd.add_option("--brightness", opts->gain, "brightness gain (1 = nominal exposure)")
          ->capture_default_str();
      cmd.add_option("--exposure", opts->exposure_s,
                     "exposure time [s] for motion blur, e.g. 0.01 (0 = none; 5 samples)")
          ->capture_default_str();
      cmd.add_option("--tag-size", opts->tag_size_m, "tag size at the outer black edge [m]")
          ->capture_default_str();
      cmd.add_option("--background", opts->background_photo,
                     "wall photo (default: opencv-doc's building.jpg, procedural if absent)");
      cmd.add_option("--robot", opts->robot_model,
                     "robot model YAML (default: robot_sim/models/humanoid.yaml)");
      return [opts] { return RunGenerate(*opts); };
    });

}  // namespace
