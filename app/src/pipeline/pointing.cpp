#include "pointguard/app/pipeline/pointing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pointguard/calibration/apriltag_family.h"
#include "pointguard/calibration/sensor_yaml.h"

namespace pointguard::app {

double PrintedTagHalfDiagonalM(const datasets::TargetsDescription& targets) {
  if (!(targets.tag_size_m > 0) || !std::isfinite(targets.tag_size_m)) {
    throw std::invalid_argument("targets: tag_size: " + std::to_string(targets.tag_size_m) + " m is not positive");
  }
  const calibration::TagFamily family(targets.tag_family);
  // tag_size is the black border's edge, width_at_border cells; the bitmap is total_width.
  const double printed_m = targets.tag_size_m * family.total_width() / family.width_at_border();
  return 0.5 * std::sqrt(2.0) * printed_m;
}

void ApplyPointingDefaults(const datasets::TargetsDescription& targets, const calibration::StereoRig& rig,
                           bool head_mounted, control::ControllerConfig& config) {
  config.gaze_radius = std::max(0.5 * rig.BaselineM(), PrintedTagHalfDiagonalM(targets)) + kGazeTrackingMarginM;
  config.gaze_margin = 0.0;
  config.grasp_radius = 0.0;
  config.pointing = true;  // cards beyond the arm's reach are pointed at, not reached for
  if (head_mounted) {
    config.torso_rotation_mobility = 0.0;
    config.torso_translation_mobility = 0.0;
  }
}

datasets::TargetsDescription DefaultTargetCards() {
  return {"tag36h11", 0.08, {{0, datasets::Hand::kRight}, {1, datasets::Hand::kLeft}}};
}

FixedRig ReadFixedRig(const std::filesystem::path& dir, const std::filesystem::path& targets_yaml) {
  const std::filesystem::path mav0 = std::filesystem::exists(dir / "mav0") ? dir / "mav0" : dir;
  FixedRig fixed{calibration::ReadStereoRig(mav0 / "cam0" / "sensor.yaml", mav0 / "cam1" / "sensor.yaml"),
                 DefaultTargetCards()};
  if (!targets_yaml.empty()) {
    fixed.targets = datasets::ReadTargetsYaml(targets_yaml);
  } else if (std::filesystem::exists(mav0 / "targets0" / "sensor.yaml")) {
    fixed.targets = datasets::ReadTargetsYaml(mav0 / "targets0" / "sensor.yaml");
  }
  return fixed;
}

}  // namespace pointguard::app
