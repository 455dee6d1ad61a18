#pragma once
// The robot file: a small YAML beside a URDF naming what a URDF does not say (docs/robot-model.md
// lists every field). Reading it checks only its own syntax and types; names of links and joints
// are checked against the URDF by ImportRobot (import.h).
//
// Every error is a RobotFileError whose message starts with the file (and line where known),
// then names the field and the value, e.g.
//   "talos.yaml:12: hands.right.link: 'arm_right_9_link' is not a link of talos_reduced.urdf".

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pointguard/control/distance.h"

namespace pointguard::robot_model {

class RobotFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct HandSpec {
  std::string link;                                    // the hand's URDF link
  Eigen::Vector3d tip_xyz = Eigen::Vector3d::Zero();  // m, the task point in that link's frame
  std::vector<std::string> avoidance_joints;          // joints collision avoidance may move
  int line = 0;                                       // of `hands.<side>` in the robot file
};

struct CameraSpec {
  std::string link;                                // URDF link the stereo rig is fixed to
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // m, rig midpoint in the link frame
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // rad, turns the link frame into the optical frame
  double baseline = 0.0;                          // m, between the two cameras
  int line = 0;
};

struct RobotFile {
  std::filesystem::path file;  // the robot file itself; every path below is resolved against it
  std::string name;            // optional; the URDF's robot name when empty
  std::filesystem::path urdf;
  std::optional<std::filesystem::path> srdf;
  std::vector<std::filesystem::path> package_paths;  // roots under which package://NAME/ is NAME/

  // rest: an SRDF group_state name, or a joint map (joints not named are 0); clamped into limits.
  std::optional<std::string> rest_state;
  std::map<std::string, double> rest_joints;
  // rest_joints: {joint: value} set over `rest` (e.g. elbows out of an SRDF pose that leaves the
  // fitted capsules inside d_a).
  std::map<std::string, double> rest_overrides;

  std::vector<std::string> locked_joints;
  HandSpec right, left;
  CameraSpec camera;
  std::vector<std::string> gaze_joints;
  std::vector<std::string> torso_links;

  // Optional.
  std::map<std::string, double> parameters;              // d_a, d_b, k
  std::map<std::string, double> gains;                   // parameters.gains
  std::map<std::string, double> velocity_limits;         // rad/s or m/s per joint, replaces the cap
  std::map<std::string, std::pair<double, double>> joint_limits;  // per joint [lower, upper]
  std::map<std::string, std::vector<control::Primitive>> link_primitives;  // given by hand
  std::optional<double> base_height;  // m, B above the floor at rest; default: the SRDF root pose
  int collision_samples = 10000;      // postures sampled for the matrix without an SRDF
  unsigned collision_seed = 1;

  // Line of each top-level or nested field read ("hands.right.link" -> 14), for messages.
  std::map<std::string, int> lines;
  // "FILE:LINE: field: " (or "FILE: field: " when the line is unknown).
  std::string Where(const std::string& field) const;
};

RobotFile ReadRobotFile(const std::filesystem::path& file);

// True when the YAML file at `file` is a robot file (a top-level `urdf:` key), false for the
// native model format. Throws RobotFileError when it cannot be read or parsed.
bool IsRobotFile(const std::filesystem::path& file);

}  // namespace pointguard::robot_model
