#pragma once
// The controller's parameters for pointing at AprilTag cards that the robot's own cameras
// track (paper experiments 6 and 8), derived from the cards and the rig rather than guessed.
//
// A pointing hand aims at its tag but must not cover it: the tag is the robot's only way of
// knowing where the target is. Occlusion avoidance keeps the arms out of a gaze capsule from
// the camera (the midpoint of the stereo pair) to each goal. For that capsule to keep the
// tag detectable from both eyes it must hold every line of sight from either camera centre to
// any point of the printed tag: with eyes within b/2 of the capsule's start and the tag
// within r_tag of its end, every such line stays within max(b/2, r_tag) of the axis (the
// distance to the axis is a convex combination of the two ends' distances), and the end cap
// holds the tag itself. So
//
//   gaze_radius  = max(b/2, r_tag) + kGazeTrackingMarginM
//   gaze_margin  = 0   the capsule runs up to the goal (its cap covers the card)
//   grasp_radius = 0   a pointing hand never grasps: the capsule never switches off
//
// r_tag is the half-diagonal of the family's whole bitmap (for tag36h11 the black border and
// the white ring around it, which the quad detector needs as much as the black square). The hand then stops where
// its capsule meets the gaze capsule, beside the card's view cone, pointing at the tag: the
// collision-avoidance controller (paper Eq. 2-7) reaches for the target in its nullspace,
// which slides the hand along the capsule to the point nearest the target.
//
// Head-mounted cameras (sim) also keep the upper body upright (no torso lean or shift): the
// arc targets lie beyond the arms' reach, and leaning towards them carries the cameras up to
// 0.17 m closer, where the two cards no longer fit in the 55 degree vertical view; a target
// out of view is lost like a hidden one.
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

// Sets gaze_radius, gaze_margin and grasp_radius (and, head-mounted, the torso mobilities) of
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
