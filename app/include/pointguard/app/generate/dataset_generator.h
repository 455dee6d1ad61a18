#pragma once
// `pointguard generate SCENARIO --out DATASET`: renders a synthetic stereo dataset of the
// simulated humanoid's head cameras looking at two AprilTag targets, and writes it in the
// ASL/EuRoC layout with its ground truth (datasets/euroc_dataset.h).
//
// The robot stands at its rest configuration with the head tilted down (robot_sim's
// kGeneratePosture; kOccludedPosture for `occluded`); its own segments are drawn as
// occluders, the cameras sit at the model's `camera` point. Target 0 is the right hand's,
// target 1 the left hand's. The same options give byte-identical datasets.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <Eigen/Geometry>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/robot_sim/stereo_renderer.h"

namespace pointguard::app {

struct GenerateOptions {
  std::string scenario;                   // robot_sim::TargetMotion::Names()
  std::filesystem::path out;              // DATASET directory
  int width_px = 640;
  int height_px = 480;
  double rate_hz = 10;                    // frame rate [Hz]
  double duration_s = 10;                 // [s]
  std::uint64_t seed = 1;                 // random walk, textures and sensor noise
  double noise_sigma = 0;                 // sensor noise [grey levels]; 0 = clean images
  double blur_sigma_px = 0;               // optical blur [px]; 0 = sharp
  double gain = 1;                        // brightness factor
  double exposure_s = 0;                  // motion blur over this exposure [s]; 0 = none
  double tag_size_m = 0.08;               // outer black edge [m]
  std::filesystem::path background_photo; // wall texture; empty = opencv-doc's building.jpg
  std::filesystem::path robot_model;      // empty = robot_sim/models/humanoid.yaml
  // A directory with cam0/sensor.yaml and cam1/sensor.yaml (e.g. a EuRoC dataset's mav0/):
  // its intrinsics, distortion, resolution (instead of width/height) and the pose of cam1 in
  // cam0, mounted with the rig's midpoint and orientation where the head's cameras are.
  // Empty = the humanoid's own head rig.
  std::filesystem::path rig_dir;
};

// The frames of a synthetic sequence, rendered on demand: what GenerateDataset writes, and
// what a test compares a written dataset with.
class SyntheticSequence {
 public:
  struct Frame {
    std::int64_t t_ns = 0;
    std::array<Eigen::Isometry3d, 2> X_BT;  // targets 0 (right hand's) and 1 (left hand's)
    robot_sim::StereoView view;
  };

  // Loads the robot and the background, builds the rig; throws as GenerateDataset.
  explicit SyntheticSequence(const GenerateOptions& options);
  ~SyntheticSequence();

  std::size_t size() const;  // frames: duration x rate, at least one
  const calibration::StereoRig& rig() const;
  const datasets::TargetsDescription& targets() const;
  std::int64_t TimestampNs(std::size_t k) const;
  // Frame k in [0, size()); the same k always gives the same images.
  Frame Render(std::size_t k);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Invariant: frames == number of stereo pairs written; render + write <= seconds.
struct GenerateReport {
  std::size_t frames = 0;
  double seconds = 0;         // wall time of the whole run [s]
  double cpu_seconds = 0;     // processor time of the whole run [s] (one core: <= seconds)
  double render_seconds = 0;  // of which rendering [s]
  double write_seconds = 0;   // of which PNG encoding and csv writing [s]
  bool stopped_by_signal = false;  // SIGINT/SIGTERM: `frames` whole frames were written
};

// Throws std::invalid_argument for bad options (naming the option and value) and
// std::runtime_error for files that cannot be read or written. `progress(done, total)` is
// called after every frame when given.
GenerateReport GenerateDataset(const GenerateOptions& options,
                               const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace pointguard::app
