#pragma once
// `pointguard perception-node`: the perception half of the two-process deployment.
//
// Runs the stereo AprilTag perception (the run's PerceptionStage: detection in windows
// around the predicted targets, triangulation, tracking) on one of three sources, in real
// time, and publishes every tracked target on rt/pointguard/targets and each hand's target
// on rt/pointguard/target_right|left, in B:
//
//   dataset  an ASL/EuRoC dataset, played at its own timestamps (x speed); the rig is fixed
//            in B by T_BS;
//   camera   perception's CameraFrameSource (cv::VideoCapture): two inputs or one
//            side-by-side input, each a device, a video file, an image-sequence pattern, a
//            URL or a GStreamer pipeline, with the rig's calibration (fixed in B). Recordings
//            play at the rig's rate, live devices as fast as they deliver;
//   sim      the renderer in the loop (perception's SimFrameSource over the run's SimWorld):
//            two AprilTag cards moving in front of the robot, seen by its head cameras from
//            the posture the control node last published on rt/joint_states (the initial
//            posture until one arrives), with the arms as occluders. Tracking is in W; the
//            targets are published in B of the posture at capture.
//
// Stamps are wall-clock time: a target's stamp is the time of its last sighting, so a
// consumer's staleness check sees what the tracker sees.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/pipeline/run_config.h"
#include "pointguard/perception/target_perception.h"

namespace pointguard::app::dds {

enum class PerceptionSource { kDataset, kCamera, kSim };

struct PerceptionNodeOptions {
  std::uint32_t domain_id = 0;
  DomainConfig config;
  PerceptionSource source = PerceptionSource::kDataset;
  std::filesystem::path dataset;      // kDataset: ASL/EuRoC layout with targets0/sensor.yaml
  std::string camera;                 // kCamera: a camera spec (perception::ParseCameraSpec)
  std::filesystem::path calibration;  // kCamera: directory with cam0/ and cam1/ sensor.yaml (or mav0/)
  // kCamera: a targets0 sensor.yaml; empty: the calibration directory's targets0, else
  // tag36h11 ids 0 (right hand) and 1 (left hand), 8 cm.
  std::filesystem::path targets;
  std::string sim;                    // kSim: a target motion (robot_sim::TargetMotion::Names())
  SimSettings sim_settings;           // kSim: motion duration, seed, noise, image size
  double sim_rate_hz = 10.0;          // kSim: camera rate [Hz]
  std::filesystem::path model;        // kSim: robot model YAML; empty: robot_sim/models/humanoid.yaml
  bool loop = false;                  // start over at the end (a fresh tracker each pass)
  double speed = 1.0;                 // playback speed of recordings and the sim: 2 plays twice as fast
  double duration = 0.0;              // [s]; 0: to the end of the input (or forever with loop)
  perception::TargetPerceptionSettings settings;
};

struct PerceptionNodeReport {
  std::int64_t frames = 0;          // processed
  std::int64_t dropped_frames = 0;  // the source could not deliver
  std::int64_t passes = 0;          // times through the input
  std::int64_t robot_states = 0;    // kSim: joint states received and rendered from
  StatePublisherStats published;
};

// Throws std::runtime_error (or std::invalid_argument) naming the option and value for bad
// options, an input that cannot be opened, or a dataset without targets.
PerceptionNodeReport RunPerceptionNode(const PerceptionNodeOptions& options, std::FILE* log);

}  // namespace pointguard::app::dds
