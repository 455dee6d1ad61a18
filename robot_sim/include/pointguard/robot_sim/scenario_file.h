#pragma once
// Scenario files: a ScenarioSpec (scenario.h) written as YAML, for `pointguard scenario FILE`.
// robot_sim/scenarios/example.yaml documents every field:
//
//   name: reach_across                      # optional; default: the file's stem
//   description: the right hand reaches across the chest
//   duration: 4.0                           # s, required, > 0
//   initial: {r_elbow: -1.2}                # joint name -> value (rad or m); the rest at rest
//   events:                                 # required (may be empty); t in s, points in W (m)
//     - {t: 0.0, hand: right, p_W: [0.30, 0.10, 0.85]}
//     - {t: 1.0, gaze: [1.0, 0.0, 1.0]}     # the point the camera aims at
//   walk: {distance: 1.5, step_length: 0.2, step_period: 0.8, step_height: 0.04, start_time: 0.5}
//   gaze_capsules: false                    # occlusion avoidance (paper experiment 8)
//   object: {hand: right, a: [0, -0.1, -0.12], b: [0, 0.1, -0.12], radius: 0.03}  # in the hand link
//   gains: {alpha_ca: 3.0}                  # ControllerConfig overrides by name
//
// Set-up code: it allocates and throws ScenarioFileError, whose message starts with the file
// and the line, then names the field and the value, e.g.
// "reach.yaml:7: events[1].hand: 'middle' is not 'right' or 'left'". Joint and gain names are
// checked against the robot model and the controller here, so that a typo is reported with
// its line rather than when the run starts.

#include <filesystem>
#include <stdexcept>
#include <string_view>

#include "pointguard/control/robot_model.h"
#include "pointguard/robot_sim/scenario.h"

namespace pointguard::robot_sim {

class ScenarioFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a YAML document; `source` names it in messages (usually the file name) and gives the
// default name (its stem).
ScenarioSpec ParseScenario(std::string_view yaml_text, std::string_view source, const control::RobotModel& model);
// Throws ScenarioFileError "scenario file 'x': does not exist" (or cannot be read).
ScenarioSpec LoadScenarioFile(const std::filesystem::path& file, const control::RobotModel& model);

}  // namespace pointguard::robot_sim
