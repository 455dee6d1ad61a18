#pragma once
// The 10 Hz perception step of a run, for the two camera mountings:
//
//   fixed  (datasets, live cameras): the rig is fixed in B (T_BS); TargetPerception detects
//          (in windows around the predicted targets) and tracks in B; F = B.
//   head   (sim): the cameras ride on the head, so X_BC0 changes every frame. Detection
//          triangulates in C0; each sighting is moved into W by the head pose at capture and
//          the tracker filters in W, where the targets' motion is their own (a frame that
//          moves with the head would make every head turn look like target motion); F = W.
//
// Either way the result holds each hand's track in F and X_WF: what the controller needs.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/app/pipeline/closed_loop.h"
#include "pointguard/calibration/camera_model.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/target_perception.h"

namespace pointguard::app {

// One processed frame. Invariant: targets[i] is targets0's target i predicted to capture_ns,
// in F; detection is in the detector's frame (F for fixed, C0 for head); X_WC0 is the left
// camera in W at capture.
struct PerceptionResult {
  std::int64_t capture_ns = 0;
  std::size_t index = 0;
  perception::StereoDetection detection;
  std::vector<perception::TrackedTarget> targets;
  TargetHandoff handoff;
  Eigen::Isometry3d X_WC0 = Eigen::Isometry3d::Identity();
  double processing_s = 0;  // wall time of detection + tracking [s]
};

class PerceptionStage {
 public:
  // Fixed mounting: `rig` is in B, X_WB the base in W (constant: the robot does not walk).
  static std::unique_ptr<PerceptionStage> Fixed(const calibration::StereoRig& rig,
                                                const datasets::TargetsDescription& targets,
                                                const perception::TargetPerceptionSettings& settings,
                                                const Eigen::Isometry3d& X_WB);
  // Head mounting: `rig`'s X_BC0 is ignored; each frame comes with its X_WC0.
  static std::unique_ptr<PerceptionStage> Head(const calibration::StereoRig& rig,
                                               const datasets::TargetsDescription& targets,
                                               const perception::TargetPerceptionSettings& settings);
  virtual ~PerceptionStage() = default;

  // Processes one frame captured with the left camera at X_WC0 (ignored by Fixed).
  virtual const PerceptionResult& Process(const datasets::StereoFrame& frame, const Eigen::Isometry3d& X_WC0) = 0;
  const datasets::TargetsDescription& targets() const { return targets_; }
  const calibration::StereoRig& rig() const { return rig_; }  // as the detector sees it

 protected:
  PerceptionStage(const calibration::StereoRig& rig, const datasets::TargetsDescription& targets)
      : rig_(rig), targets_(targets) {}
  // Fills result_.handoff from the tracks (the first target of each hand).
  void FillHandoff(const std::vector<perception::TargetTrack>& tracks, const Eigen::Isometry3d& X_WF);

  calibration::StereoRig rig_;
  datasets::TargetsDescription targets_;
  PerceptionResult result_;
};

}  // namespace pointguard::app
