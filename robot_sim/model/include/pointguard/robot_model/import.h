#pragma once
// A URDF robot as a control::RobotDescription (docs/robot-model.md):
//   - the URDF root link is B; three planar heel joints (x, y, yaw; group "heel") carry it over
//     the floor of W, as the native model's, so that walking moves it;
//   - locked joints are fixed at their rest value and merged with fixed joints, so that every
//     remaining link has one moving joint;
//   - collision geometry becomes enclosing spheres and capsules (capsule_fit.h); segments are
//     the links with collision geometry, those behind a fixed joint merged into their parent's;
//   - pairs are the hands' distal segments (moved by each hand's last avoidance joint) against
//     every segment the collision matrix keeps, as the paper's 28.
// Throws RobotFileError naming the file, the field and the value for anything wrong.

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pointguard/control/robot_model.h"
#include "pointguard/robot_model/collision_matrix.h"
#include "pointguard/robot_model/robot_file.h"

namespace pointguard::robot_model {

// One collision element's fit (or a link's primitives given by hand).
struct ElementFit {
  std::string link;            // URDF link
  int element = 0;             // its index among the link's collision elements
  std::string source;          // mesh, cylinder, box, sphere, given
  std::string mesh;            // resolved file, for a mesh
  size_t vertices = 0;         // points the enclosure was verified on
  double enclosed_fraction = 0.0;
  double hull_volume = 0.0;    // m^3, of the convex hull of the geometry (the shape's own for primitives)
  double fit_volume = 0.0;     // m^3, of the union of its primitives
  double volume_ratio = 0.0;   // fit / hull; 0 when the hull is degenerate
  int primitives = 0;
  // Where the geometry sits, for drawing it: its model link and its frame there (mesh
  // vertices are scaled by `scale`, then posed by X_CE).
  std::string control_link;
  Eigen::Isometry3d X_CE = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

// Where a URDF link sits in the model: in the frame of the control link (joint) it is merged into.
struct LinkFrame {
  std::string link;
  std::string control_link;  // joint name of the model; the base's is "heel_yaw"
  Eigen::Isometry3d X_CL = Eigen::Isometry3d::Identity();
};

struct VelocityCap {
  std::string joint;
  double urdf = 0.0;  // rad/s or m/s as the URDF says (0: not given)
  double used = 0.0;
};

struct ImportReport {
  std::string urdf_name;
  double base_height = 0.0;  // m, B above W's floor at rest
  std::vector<ElementFit> fits;
  std::vector<LinkFrame> link_frames;
  std::map<std::string, std::vector<std::string>> segment_links;  // segment -> its URDF links
  std::vector<VelocityCap> velocity_caps;                         // joints whose speed was capped
  std::vector<std::string> continuous_joints;                     // limited to +-pi unless given
  std::vector<std::string> warnings;
  CollisionMatrix matrix;
  Eigen::Vector3d optical_axis_L = Eigen::Vector3d::UnitZ();  // camera z in its model link's frame
};

struct ImportedRobot {
  control::RobotDescription description;
  ImportReport report;
};

ImportedRobot ImportRobot(const RobotFile& file);
ImportedRobot ImportRobot(const std::filesystem::path& robot_file);

// The heel joints the importer adds and the speed caps it applies: the native humanoid's.
inline constexpr const char* kHeelJoints[3] = {"heel_x", "heel_y", "heel_yaw"};
struct SpeedCaps {
  double arm = 2.5;               // rad/s
  double head = 2.0;              // rad/s
  double torso = 0.5;             // rad/s
  double prismatic = 0.2;         // m/s, any non-heel prismatic joint
  double heel_translation = 0.8;  // m/s
  double heel_rotation = 1.0;     // rad/s
};

}  // namespace pointguard::robot_model
