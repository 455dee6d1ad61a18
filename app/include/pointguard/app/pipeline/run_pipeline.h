#pragma once
// `pointguard run`: the whole system, end to end.
//
//   source (dataset | camera | sim render) -> perception (10 Hz) -> target hand-off
//     -> controller (200 Hz) -> simulated robot -> log, targets, DDS, video, plots
//
// Lockstep (datasets and sim, the default): one thread walks the LockstepScheduler's
// timeline (captures, perception results a modelled latency later, 5 ms control ticks) on a
// simulated clock; the same inputs give bit-identical log.csv and targets.csv.
// Real time (--realtime, always for cameras): a capture thread, a perception thread, the
// 200 Hz control thread on absolute deadlines (SCHED_FIFO and mlockall when permitted), and
// the DDS publisher and log writer threads; every hand-off is a lock-free SPSC queue, and the
// control thread never allocates, blocks or does I/O.
//
// OUT/ holds log.csv (one row per tick), targets.csv (tracked targets, the ground-truth
// columns, in B), inputs.csv (every hand-off as the controller received it: the recorded
// target stream replay re-runs from), summary.json, fig7.png, targets.png, hand_error.png
// and stereo.mp4 (detections, tracked targets, gaze lines and the robot's capsules).
// SIGINT/SIGTERM end the run as its end would: everything recorded so far is written.
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "pointguard/app/pipeline/run_config.h"
#include "pointguard/app/record/video_writer.h"

namespace pointguard::app {

enum class SourceKind { kDataset, kCamera, kSim };
const char* SourceKindName(SourceKind kind);  // "dataset" | "camera" | "sim"

struct RunOptions {
  SourceKind source = SourceKind::kSim;
  std::string input;        // dataset directory, camera spec, or sim motion (arc, occluded, ...)
  std::string out = "out/run";
  std::string config_file;  // YAML overrides (run_config.h); empty: none
  std::string model;        // robot model YAML; empty: robot_sim/models/humanoid.yaml
  std::string calibration;  // cameras: directory with cam0/ and cam1/ sensor.yaml
  std::string targets;      // cameras: targets0 sensor.yaml; empty: tag36h11 ids 0 (right), 1 (left), 8 cm
  bool realtime = false;
  bool no_dds = false;
  std::optional<double> duration_s;          // overrides sim.duration_s; limits datasets and cameras
  std::optional<bool> occlusion_avoidance;   // overrides sim.occlusion_avoidance
  std::optional<bool> walk;                  // overrides sim.walk
  bool video = true;
  VideoCodec video_codec = VideoCodec::kMpeg4;  // record/video_writer.h: the cheap MPEG-4 or H.264
  bool plots = true;
  // Replay: re-run the controller from a recorded inputs.csv instead of perception.
  std::string replay_inputs;
  // Replay of a lockstep run stopped by a signal: stop after the ticks that run made.
  std::optional<std::int64_t> max_ticks;
};

// Runs and writes OUT; returns summary.json's content. Prints progress and the one-screen
// summary to `console`. Throws std::runtime_error naming the file, field or input for bad
// input (config, dataset, camera spec, model).
nlohmann::json RunPipeline(const RunOptions& options, std::ostream& console);

// The one-screen summary of a finished run.
void PrintRunSummary(const nlohmann::json& summary, std::ostream& console);

// Registers the "run" kind with `pointguard replay`: a lockstep run re-runs from its
// recorded inputs (the dataset or the sim scenario), a real-time run from its inputs.csv.
bool RegisterRunReplay();

}  // namespace pointguard::app
