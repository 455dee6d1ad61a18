#include "pointguard/app/pipeline/pointing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pointguard/calibration/apriltag_family.h"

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
  if (head_mounted) {
    config.torso_rotation_mobility = 0.0;
    config.torso_translation_mobility = 0.0;
  }
}

}  // namespace pointguard::app
