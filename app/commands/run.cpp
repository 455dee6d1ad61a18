// `pointguard run --dataset DIR | --camera SPEC | --sim MOTION`: the full pipeline, closed loop.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "pointguard/app/command.h"
#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace {

namespace app = pointguard::app;

struct RunCommandOptions {
  app::RunOptions run;
  std::string dataset, camera, sim;
  std::string occlusion;  // "", "on", "off"
  bool walk = false;
  bool no_video = false;
  std::string video_codec = "mpeg4";
  bool no_plots = false;
  double duration = 0;
};

int RunCommand(RunCommandOptions o) {
  const int sources = !o.dataset.empty() + !o.camera.empty() + !o.sim.empty();
  if (sources != 1) throw std::runtime_error("give exactly one of --dataset DIR, --camera SPEC, --sim MOTION");
  if (!o.dataset.empty()) {
    o.run.source = app::SourceKind::kDataset;
    o.run.input = o.dataset;
  } else if (!o.camera.empty()) {
    o.run.source = app::SourceKind::kCamera;
    o.run.input = o.camera;
  } else {
    o.run.source = app::SourceKind::kSim;
    o.run.input = o.sim;
  }
  if (!o.occlusion.empty()) o.run.occlusion_avoidance = o.occlusion == "on";
  if (o.walk) o.run.walk = true;
  if (o.duration > 0) o.run.duration_s = o.duration;
  o.run.video = !o.no_video;
  app::ParseVideoCodec(o.video_codec, o.run.video_codec);  // CLI11 checked the name
  o.run.plots = !o.no_plots;
  const app::ScopedStopHandlers stop_handlers;
  const nlohmann::json summary = app::RunPipeline(o.run, std::cout);
  app::PrintRunSummary(summary, std::cout);
  // What this run wrote: no plots with --no-plots (or a run too short to plot), no video with --no-video.
  std::string written;
  for (const char* file : {"log.csv", "targets.csv", "inputs.csv", "summary.json", "fig7.png", "targets.png",
                           "hand_error.png", "stereo.mp4"}) {
    const bool plot = std::string_view(file).ends_with(".png");
    const bool video = std::string_view(file).ends_with(".mp4");
    if ((plot && !o.run.plots) || (video && !o.run.video)) continue;
    if (!std::filesystem::exists(std::filesystem::path(o.run.out) / file)) continue;
    written += (written.empty() ? "" : ", ") + std::string(file);
  }
  std::cout << "outputs in " << o.run.out << "/ (" << written << ")\n";
  return summary["penetrations"].get<std::int64_t>() == 0 ? 0 : 1;
}

const bool kRunReplayRegistered = app::RegisterRunReplay();

const bool kRunRegistered = app::RegisterCommand(
    "run", "the full pipeline closed loop: stereo source -> perception -> controller -> simulated robot",
    [](CLI::App& cmd) -> app::CommandRunner {
      auto o = std::make_shared<RunCommandOptions>();
      cmd.add_option("--dataset", o->dataset, "ASL/EuRoC stereo dataset directory (camera fixed in B by T_BS)");
      cmd.add_option("--camera", o->camera,
                     "live stereo input, always real time: 'L,R' (device index, path, video file, "
                     "image pattern like left_%04d.png, URL), 'sbs:INPUT' (side by side) or 'L_PIPE || R_PIPE' (GStreamer)");
      cmd.add_option("--sim", o->sim, "vision in the loop: rendered head cameras; target motion arc, static, random_walk, fast, occluded");
      cmd.add_option("--out", o->run.out, "output directory")->capture_default_str();
      cmd.add_flag("--realtime", o->run.realtime,
                   "threads for capture, perception, control (200 Hz, absolute deadlines) and publishing; default lockstep");
      cmd.add_flag("--no-dds", o->run.no_dds, "do not publish on DDS (default: loopback only)");
      cmd.add_option("--config", o->run.config_file, "YAML overriding controller, perception, dds and sim parameters");
      cmd.add_option("--model", o->run.model, "robot model YAML (default robot_sim/models/humanoid.yaml)");
      cmd.add_option("--calibration", o->run.calibration, "--camera: directory with cam0/ and cam1/ sensor.yaml (a calibrate output or a dataset)");
      cmd.add_option("--targets", o->run.targets, "--camera: the tags' sensor.yaml (default: the calibration's targets0/sensor.yaml if it has one, else tag36h11 ids 0 right, 1 left, 8 cm)");
      cmd.add_option("--duration", o->duration, "seconds to run (sim: default 12; datasets: whole; cameras: until Ctrl-C)")
          ->check(pointguard::app::Seconds());
      cmd.add_option("--occlusion-avoidance", o->occlusion, "the gaze-line capsules that keep the arms out of the view: on (default) or off")
          ->check(CLI::IsMember({"on", "off"}));
      cmd.add_flag("--walk", o->walk, "sim: walk 0.4 m towards the targets while pointing");
      cmd.add_flag("--no-video", o->no_video, "do not write stereo.mp4");
      cmd.add_option("--video-codec", o->video_codec,
                     "stereo.mp4's codec: mpeg4 (~2 ms CPU a frame; VLC, mpv, QuickTime, not browsers) or h264 (plays everywhere, ~10 ms a frame)")
          ->check(CLI::IsMember({"h264", "mpeg4"}))
          ->capture_default_str();
      cmd.add_flag("--no-plots", o->no_plots, "do not draw the PNG plots");
      return [o] { return RunCommand(*o); };
    });

}  // namespace
