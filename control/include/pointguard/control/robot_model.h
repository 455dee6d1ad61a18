#pragma once
// The robot model: joints (a kinematic tree rooted in the world frame W), collision segments
// made of spheres and capsules, named body-fixed points, collision pairs, the default control
// parameters, and the roles the controller reads instead of one robot's names: each joint's
// role, the end-effectors with their limbs, the camera and the torso.
//
// RobotDescription is plain data that a loader (robot_sim/robot_model_file.h) or a test fills.
// RobotModel is the immutable, validated form the hot code reads. Every link is the frame of
// the joint of the same index after that joint's motion: link i moves with q[i] and all of
// its ancestors. kWorld (-1) is the world frame W.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pointguard/control/distance.h"

namespace pointguard::control {

// The world frame W, as a parent or link index.
inline constexpr int kWorld = -1;

// A description that fails validation. The message names the field path and the value,
// e.g. "joints[4].parent: 'l_elbow_x' is not a joint"; loaders prefix the file name.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { kRevolute, kPrismatic };

// What a joint is for, which decides whether and how much the controller moves it.
enum class JointRole {
  kBase,  // the base on the floor (walking sets it): never commanded
  kBody,  // the upper body on the base (the paper's 6-DOF virtual link)
  kGaze,  // turns the camera; without any, the gaze task is off
  kLimb,  // the arms
};
const char* JointRoleName(JointRole role);

struct JointDescription {
  std::string name;
  std::string parent;  // name of the parent joint's link; "" is the world W
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // in the joint frame; normalised
  Eigen::Vector3d origin_xyz = Eigen::Vector3d::Zero();  // m, joint frame in the parent at q = 0
  Eigen::Vector3d origin_rpy = Eigen::Vector3d::Zero();  // rad, fixed-axis roll, pitch, yaw (URDF)
  double lower = 0.0;     // rad or m
  double upper = 0.0;     // rad or m
  double velocity = 0.0;  // rad/s or m/s, the speed limit, > 0
  double rest = 0.0;      // rad or m, the initial configuration
  std::optional<double> centre;  // rad or m, the joint-limit cost centre; mid-range if absent
  std::string group;      // a free label, e.g. "right_arm"
  JointRole role = JointRole::kLimb;
  bool avoidance = false; // collision avoidance may move this joint
};

struct SegmentDescription {
  std::string name;
  std::string parent;                 // link the segment is fixed to; "" is the world W
  std::vector<Primitive> primitives;  // in the parent link frame
};

// A named body-fixed point, e.g. a hand tip (task point) or the camera centre (gaze origin).
struct PointDescription {
  std::string name;
  std::string parent;                              // link; "" is the world W
  Eigen::Vector3d p_LP = Eigen::Vector3d::Zero();  // m, in the parent link frame
};

enum class PairSelection {
  kListed,          // exactly the listed pairs (the paper's 28)
  kAllNonAdjacent,  // every pair that can move relatively and does not touch at rest
};

// A hand the controller points with.
struct EndEffectorDescription {
  std::string name;  // e.g. "right"
  std::string tip;   // the task point (a point name)
  // The segments that carry the hand (hand first): their pairs are the ones a held object and
  // a contact goal leave out or rest. Empty: the segments on the tip's chain from its link up
  // to the link of the last avoidance joint (the hand and forearm of the paper).
  std::vector<std::string> limb;
};

// The camera the gaze task turns and the gaze capsules start from.
struct CameraDescription {
  std::string point;  // a point name; "" for none
  Eigen::Vector3d optical_axis_L = Eigen::Vector3d::UnitX();  // in the point's link frame
};

// The torso that contact goals rest on.
struct TorsoDescription {
  std::vector<std::string> segments;  // empty: every segment on the upper-body link
  Eigen::Vector3d forward_U = Eigen::Vector3d::UnitX();  // forward axis in the upper-body link
};

struct ControlParameters {
  double d_a = 0.04;  // m, yellow zone starts (blending begins), paper Eq. 14
  double d_b = 0.01;  // m, orange zone starts (collision avoidance only)
  double k = 10.0;    // 1/s, virtual spring: F = k (d_a - d) is a separation speed in m/s
  std::map<std::string, double, std::less<>> gains;  // further named controller gains
};

struct RobotDescription {
  std::string name;
  std::string base;        // link of the heel frame B
  std::string upper_body;  // link of the upper body (end of the 6-DOF virtual link)
  std::vector<JointDescription> joints;
  std::vector<SegmentDescription> segments;
  std::vector<PointDescription> points;
  std::vector<std::pair<std::string, std::string>> pairs;
  PairSelection pair_selection = PairSelection::kListed;
  ControlParameters parameters;
  std::vector<EndEffectorDescription> end_effectors;
  CameraDescription camera;
  TorsoDescription torso;
};

struct Joint {
  std::string name;
  int parent = kWorld;  // link index
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the joint frame
  Eigen::Isometry3d X_PJ0 = Eigen::Isometry3d::Identity();  // joint frame in parent at q = 0
  double lower = 0.0, upper = 0.0, velocity = 0.0, rest = 0.0, centre = 0.0;
  std::string group;
  JointRole role = JointRole::kLimb;
  bool avoidance = false;
};

struct Segment {
  std::string name;
  int link = kWorld;
  std::vector<Primitive> primitives;  // in the link frame
};

struct BodyPoint {
  std::string name;
  int link = kWorld;
  Eigen::Vector3d p_LP = Eigen::Vector3d::Zero();  // m
};

// Two segment indices, a < b not required; for the paper's pairs `a` is the arm segment.
struct SegmentPair {
  int a = -1;
  int b = -1;
};

struct EndEffector {
  std::string name;
  int tip_point = -1;  // index into points()
  int link = kWorld;   // the tip's link
  std::vector<int> limb_segments;  // hand first (may be empty)
  std::vector<int> limb_links;     // the links of the tip's chain the limb covers, tip first
};

struct Camera {
  int point = -1;  // index into points(); -1 without a camera
  Eigen::Vector3d optical_axis_L = Eigen::Vector3d::UnitX();  // unit
};

class RobotModel {
 public:
  // Validates the description; throws ModelError naming the field path and value.
  explicit RobotModel(const RobotDescription& description);

  const std::string& name() const { return name_; }
  int num_joints() const { return static_cast<int>(joints_.size()); }  // N, the size of q
  const Joint& joint(int i) const { return joints_[static_cast<size_t>(i)]; }
  std::span<const Joint> joints() const { return joints_; }
  std::span<const Segment> segments() const { return segments_; }
  std::span<const BodyPoint> points() const { return points_; }
  std::span<const SegmentPair> collision_pairs() const { return pairs_; }
  const ControlParameters& parameters() const { return parameters_; }

  int base_link() const { return base_link_; }              // the heel frame B
  int upper_body_link() const { return upper_body_link_; }  // end of the virtual link

  std::span<const EndEffector> end_effectors() const { return end_effectors_; }
  const Camera& camera() const { return camera_; }
  // Joints of a role (ascending); empty when none has it.
  std::span<const int> RoleJoints(JointRole role) const { return role_joints_[static_cast<size_t>(role)]; }
  std::span<const int> torso_segments() const { return torso_segments_; }
  const Eigen::Vector3d& torso_forward_U() const { return torso_forward_U_; }  // unit

  // Index lookups return -1 when the name is unknown.
  int FindJoint(std::string_view name) const;
  int FindSegment(std::string_view name) const;
  int FindPoint(std::string_view name) const;
  // Set-up lookups that throw ModelError when the name is unknown.
  int JointIndex(std::string_view name) const;
  int SegmentIndex(std::string_view name) const;
  int PointIndex(std::string_view name) const;

  // Joint indices (ascending) whose group is `group`; throws ModelError if no joint has it.
  std::span<const int> GroupJoints(std::string_view group) const;
  // Joints that collision avoidance may use (ascending).
  std::span<const int> avoidance_joints() const { return avoidance_joints_; }
  // 0, 1, ..., N-1: every column.
  std::span<const int> all_joints() const { return all_joints_; }

  // Joint j moves link `link` (j is link itself or one of its ancestors). False for kWorld.
  bool Moves(int j, int link) const {
    return link != kWorld && moves_[static_cast<size_t>(link * num_joints() + j)] != 0;
  }
  // The joints that move `link`, root first. Empty for kWorld.
  std::span<const int> support(int link) const;
  // Joint indices with every parent before its children: the order FK visits them.
  std::span<const int> topological_order() const { return topological_order_; }

  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }
  const Eigen::VectorXd& velocity_limits() const { return velocity_; }
  const Eigen::VectorXd& rest_configuration() const { return rest_; }
  const Eigen::VectorXd& centre_configuration() const { return centre_; }

 private:
  std::string name_;
  std::vector<Joint> joints_;
  std::vector<Segment> segments_;
  std::vector<BodyPoint> points_;
  std::vector<SegmentPair> pairs_;
  ControlParameters parameters_;
  int base_link_ = kWorld;
  int upper_body_link_ = kWorld;
  std::vector<EndEffector> end_effectors_;
  Camera camera_;
  std::array<std::vector<int>, 4> role_joints_;
  std::vector<int> torso_segments_;
  Eigen::Vector3d torso_forward_U_ = Eigen::Vector3d::UnitX();
  std::vector<std::pair<std::string, std::vector<int>>> groups_;
  std::vector<int> avoidance_joints_;
  std::vector<int> all_joints_;
  std::vector<unsigned char> moves_;  // [link * N + joint]
  std::vector<std::vector<int>> support_;
  std::vector<int> topological_order_;
  Eigen::VectorXd lower_, upper_, velocity_, rest_, centre_;
};

// The pose of a joint frame relative to its parent for joint value q (rad or m).
Eigen::Isometry3d JointTransform(const Joint& joint, double q);

}  // namespace pointguard::control
