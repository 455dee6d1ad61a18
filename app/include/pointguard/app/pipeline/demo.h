#pragma once
// `pointguard demo`: the paper's experiment 6 with vision in the loop, end to end.
//
// Two AprilTag cards move counter-clockwise on arcs in front of the robot (robot_sim's `arc`
// motion); their paths bring the hands towards each other and across the cameras' line of
// sight. The head cameras are rendered from the robot's own posture, arms included, so the
// robot can hide its targets from itself. Three lockstep runs:
//   OUT/                   occlusion avoidance on, DDS on loopback, video and plots
//   OUT/occlusion_off/     the same scenario without the gaze-line capsules
//   OUT/replay/            `replay --check` of the first: bit for bit
// OUT/demo.json compares the two (visibility, and the cost in hand-target error).
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

namespace pointguard::app {

struct DemoOptions {
  std::string out = "out";
  double duration_s = 12.0;  // [s] of simulated time per run
  bool dds = true;
  bool compare = true;       // also run without occlusion avoidance
  bool check_replay = true;  // and replay the main run
};

// Perception's accuracy bound on clean images (perception issue: tracking RMSE <= 0.2 % of
// the depth); the demo renders without noise or blur.
inline constexpr double kCleanTrackingRmseDepthRatio = 0.002;

// Returns the exit code: 0 when the main run has no penetration, every target visible in every
// perception frame (not hidden by the robot), tracking within kCleanTrackingRmseDepthRatio,
// (when compared) lower visibility without occlusion avoidance, and (when checked) a
// bit-identical replay. OUT/demo.json holds both sides and every check.
int RunClosedLoopDemo(const DemoOptions& options, std::ostream& console);

}  // namespace pointguard::app
