#pragma once
// The controller's parameters for pointing at AprilTag cards the robot's own cameras track
// (paper experiments 6 and 8), derived from the cards and the rig. The gaze capsule must hold
// every line of sight from either eye (b/2 from its start) to the printed tag (r_tag, the
// half-diagonal of its whole bitmap), so that the hand stops beside the card's view cone:
//   gaze_radius = max(b/2, r_tag) + kGazeTrackingMarginM,  gaze_margin = grasp_radius = 0.
// A card beyond the arm's reach is pointed at (control/pointing.h: pointing on).
// Head-mounted cameras also keep the torso upright: leaning towards far targets loses the cards
// from view.
#include <filesystem>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/control/controller.h"
#include "pointguard/datasets/euroc_dataset.h"

namespace pointguard::app {

// [m] how far a goal may be from its target: the goal is a 10 Hz track predicted over the
// perception latency, about one frame of target motion (0.1 m/s x 0.1 s) at worst.
inline constexpr double kGazeTrackingMarginM = 0.01;

// [m] the half-diagonal of the printed tag of `targets` (black border plus white ring).
// Throws std::invalid_argument for an unknown family or a non-positive tag size.
double PrintedTagHalfDiagonalM(const datasets::TargetsDescription& targets);

// Sets gaze_radius, gaze_margin, grasp_radius, pointing (and, head-mounted, the torso mobilities) of
// `config` for pointing at `targets` seen through `rig`. A run's --config file is applied
// after, so every value here can still be overridden.
void ApplyPointingDefaults(const datasets::TargetsDescription& targets, const calibration::StereoRig& rig,
                           bool head_mounted, control::ControllerConfig& config);

// The cards pointguard prints and renders by default: tag36h11, 8 cm, id 0 for the right
// hand, id 1 for the left.
datasets::TargetsDescription DefaultTargetCards();

// A stereo rig fixed in B and the cards it looks at, as `run --camera` and `control-node`
// take them from a calibration directory.
struct FixedRig {
  calibration::StereoRig rig;
  datasets::TargetsDescription targets;
};

// Reads DIR/cam0/sensor.yaml and DIR/cam1/sensor.yaml (or DIR/mav0/...: a dataset works too)
// and the targets from `targets_yaml`, else DIR's targets0/sensor.yaml, else
// DefaultTargetCards(). Errors name the file and the field.
FixedRig ReadFixedRig(const std::filesystem::path& dir, const std::filesystem::path& targets_yaml = {});

}  // namespace pointguard::app
