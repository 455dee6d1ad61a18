#include "pointguard/robot_model/import.h"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "pointguard/robot_model/capsule_fit.h"
#include "pointguard/robot_model/convex_hull.h"
#include "pointguard/robot_model/mesh.h"
#include "pointguard/robot_model/srdf.h"

namespace pointguard::robot_model {
namespace {

namespace fs = std::filesystem;
using control::JointDescription;
using control::JointType;
using control::Primitive;
using Eigen::Isometry3d;
using Eigen::Vector3d;

constexpr const char* kBaseLink = "heel_yaw";  // the model link of B
constexpr double kPi = std::numbers::pi;
constexpr double kTinyRadius = 0.005;  // m: a primitive this thin is almost surely a modelling slip

std::string Quote(const std::string& s) { return "'" + s + "'"; }

std::string Num(double x) {
  std::ostringstream out;
  out.precision(12);
  out << x;
  return out.str();
}

Isometry3d ToIsometry(const urdf::Pose& pose) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

// URDF's fixed-axis roll, pitch, yaw of a rotation (R = Rz(yaw) Ry(pitch) Rx(roll)).
Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {  // gimbal lock: yaw and roll share one axis
    return {std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Matrix3d RotationFromRpy(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vector3d::UnitX()))
      .toRotationMatrix();
}

Isometry3d JointMotion(const urdf::Joint& joint, double q) {
  Isometry3d X = Isometry3d::Identity();
  const Vector3d axis = Vector3d(joint.axis.x, joint.axis.y, joint.axis.z).normalized();
  if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
    X.linear() = Eigen::AngleAxisd(q, axis).toRotationMatrix();
  } else if (joint.type == urdf::Joint::PRISMATIC) {
    X.translation() = q * axis;
  }
  return X;
}

bool IsMovable(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

// Everything the importer knows about the URDF and the robot file, cross-checked.
class Importer {
 public:
  explicit Importer(const RobotFile& file) : file_(file) {}

  ImportedRobot Run() {
    LoadUrdf();
    if (file_.srdf) srdf_ = ReadSrdf(*file_.srdf);
    CheckNames();
    ResolveRest();
    BuildTree(root_, kBaseLink, Isometry3d::Identity());
    ResolveRoles();
    BuildSegments();
    ImportedRobot out;
    out.description = Describe();
    FinishPairs(out.description);
    out.report = std::move(report_);
    return out;
  }

 private:
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw RobotFileError(file_.Where(field) + what);
  }
  std::string UrdfName() const { return file_.urdf.filename().string(); }

  void LoadUrdf() {
    std::ifstream in(file_.urdf, std::ios::binary);
    if (!in) Fail("urdf", Quote(file_.urdf.string()) + ": cannot open the URDF");
    std::ostringstream text;
    text << in.rdbuf();
    urdf_ = urdf::parseURDF(text.str());
    if (!urdf_) Fail("urdf", Quote(file_.urdf.string()) + " is not a valid URDF (urdfdom rejected it)");
    root_ = urdf_->getRoot();
    report_.urdf_name = urdf_->getName();
  }

  const urdf::Link* Link(const std::string& name) const { return urdf_->getLink(name).get(); }
  const urdf::Joint* Joint(const std::string& name) const { return urdf_->getJoint(name).get(); }

  void CheckLink(const std::string& field, const std::string& name) const {
    if (Link(name) == nullptr) Fail(field, Quote(name) + " is not a link of " + UrdfName());
  }
  void CheckJoint(const std::string& field, const std::string& name) const {
    if (Joint(name) == nullptr) Fail(field, Quote(name) + " is not a joint of " + UrdfName());
  }
  static std::string At(const std::string& field, size_t i) { return field + "[" + std::to_string(i) + "]"; }

  void CheckNames() {
    for (const char* heel : kHeelJoints) {
      if (Joint(heel) != nullptr) Fail("urdf", UrdfName() + " has a joint named " + Quote(heel) + ", a name the importer gives B's heel joints");
    }
    for (size_t i = 0; i < file_.locked_joints.size(); ++i) {
      CheckJoint(At("locked_joints", i), file_.locked_joints[i]);
      locked_.insert(file_.locked_joints[i]);
    }
    for (const auto& [side, hand] : {std::pair<const char*, const HandSpec*>{"right", &file_.right}, {"left", &file_.left}}) {
      const std::string field = std::string("hands.") + side;
      CheckLink(field + ".link", hand->link);
      for (size_t i = 0; i < hand->avoidance_joints.size(); ++i) CheckJoint(At(field + ".avoidance_joints", i), hand->avoidance_joints[i]);
    }
    if (file_.right.link == file_.left.link) Fail("hands.left.link", Quote(file_.left.link) + " is the right hand's link too");
    CheckLink("camera.link", file_.camera.link);
    for (size_t i = 0; i < file_.gaze_joints.size(); ++i) CheckJoint(At("gaze_joints", i), file_.gaze_joints[i]);
    for (size_t i = 0; i < file_.torso_links.size(); ++i) CheckLink(At("torso_links", i), file_.torso_links[i]);
    for (const auto& [joint, v] : file_.velocity_limits) CheckJoint("velocity_limits." + joint, joint);
    for (const auto& [joint, v] : file_.joint_limits) CheckJoint("joint_limits." + joint, joint);
    for (const auto& [link, v] : file_.link_primitives) CheckLink("primitives." + link, link);
    for (const auto& [joint, v] : file_.rest_joints) CheckJoint("rest." + joint, joint);
    for (const auto& [joint, v] : file_.rest_overrides) CheckJoint("rest_joints." + joint, joint);
  }

  // Limits of a movable URDF joint as the model uses them.
  std::pair<double, double> Limits(const urdf::Joint& joint) const {
    if (const auto it = file_.joint_limits.find(joint.name); it != file_.joint_limits.end()) return it->second;
    if (joint.type == urdf::Joint::CONTINUOUS) return {-kPi, kPi};
    if (!joint.limits) return {0.0, 0.0};
    return {joint.limits->lower, joint.limits->upper};
  }

  void ResolveRest() {
    if (file_.rest_state) {
      if (!srdf_) Fail("rest", Quote(*file_.rest_state) + " names an SRDF group_state, but the robot file gives no srdf");
      const auto it = srdf_->group_states.find(*file_.rest_state);
      if (it == srdf_->group_states.end()) {
        std::string known;
        for (const auto& [name, v] : srdf_->group_states) known += (known.empty() ? "" : ", ") + name;
        Fail("rest", Quote(*file_.rest_state) + " is not a group_state of " + srdf_->file.filename().string() +
                         " (it has: " + (known.empty() ? "none" : known) + ")");
      }
      for (const auto& [joint, values] : it->second) {
        if (Joint(joint) != nullptr) {
          rest_[joint] = values[0];
        } else if (values.size() == 7) {
          root_height_from_srdf_ = values[2];  // the floating root's z: B above the floor
        } else {
          report_.warnings.push_back(srdf_->file.filename().string() + ": group_state " + Quote(*file_.rest_state) +
                                     " names " + Quote(joint) + ", not a joint of " + UrdfName() + ": ignored");
        }
      }
    }
    for (const auto& [joint, value] : file_.rest_joints) rest_[joint] = value;
    for (const auto& [joint, value] : file_.rest_overrides) rest_[joint] = value;
    // Clamped into the limits, so that a rest posture from another source never breaks them.
    for (auto& [name, value] : rest_) {
      const urdf::Joint* joint = Joint(name);
      if (!IsMovable(*joint)) continue;
      const auto [lo, hi] = Limits(*joint);
      const double clamped = std::clamp(value, lo, hi);
      if (clamped != value) {
        report_.warnings.push_back("rest: " + Quote(name) + " " + Num(value) + " clamped into [" + Num(lo) + ", " + Num(hi) + "]");
      }
      value = clamped;
    }
  }

  double Rest(const urdf::Joint& joint) const {
    const auto it = rest_.find(joint.name);
    const auto [lo, hi] = Limits(joint);
    return std::clamp(it == rest_.end() ? 0.0 : it->second, lo, hi);
  }

  // Depth-first from the root: each link's model link and its pose there; each movable,
  // unlocked joint becomes a model joint.
  void BuildTree(const urdf::LinkConstSharedPtr& link, const std::string& control, const Isometry3d& X_CL) {
    frames_[link->name] = {link->name, control, X_CL};
    report_.link_frames.push_back(frames_[link->name]);
    for (const urdf::JointSharedPtr& joint : link->child_joints) {
      const urdf::LinkConstSharedPtr child = urdf_->getLink(joint->child_link_name);
      const Isometry3d X_PJ = ToIsometry(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR) {
        report_.warnings.push_back(UrdfName() + ": joint " + Quote(joint->name) + " is " +
                                   (joint->type == urdf::Joint::FLOATING ? "floating" : "planar") +
                                   ": fixed at its origin (the heel joints move B)");
      }
      if (IsMovable(*joint) && !locked_.contains(joint->name)) {
        movable_.push_back({joint.get(), control, X_CL * X_PJ});
        parent_joint_[joint->name] = control;
        BuildTree(child, joint->name, Isometry3d::Identity());
      } else {
        const double q = IsMovable(*joint) ? Rest(*joint) : 0.0;
        BuildTree(child, control, X_CL * X_PJ * JointMotion(*joint, q));
      }
    }
  }

  // Unlocked joints on the chain from B to `link`, root first.
  std::vector<std::string> Chain(const std::string& link) const {
    std::vector<std::string> chain;
    for (std::string c = frames_.at(link).control_link; c != kBaseLink; c = parent_joint_.at(c)) chain.push_back(c);
    std::reverse(chain.begin(), chain.end());
    return chain;
  }

  void ResolveRoles() {
    for (const auto& [side, hand] : {std::pair<const char*, const HandSpec*>{"right", &file_.right}, {"left", &file_.left}}) {
      const std::string field = std::string("hands.") + side;
      const std::vector<std::string> chain = Chain(hand->link);
      if (chain.empty()) {
        Fail(field + ".link", Quote(hand->link) + " is not on a chain from B (" + root_->name +
                                  ") that any unlocked joint moves");
      }
      for (size_t i = 0; i < hand->avoidance_joints.size(); ++i) {
        const std::string& j = hand->avoidance_joints[i];
        if (locked_.contains(j)) Fail(At(field + ".avoidance_joints", i), Quote(j) + " is locked (locked_joints)");
        if (!IsMovable(*Joint(j))) Fail(At(field + ".avoidance_joints", i), Quote(j) + " is a fixed joint");
        if (std::find(chain.begin(), chain.end(), j) == chain.end()) {
          Fail(At(field + ".avoidance_joints", i), Quote(j) + " is not on the chain from " + root_->name + " to " + hand->link);
        }
        avoidance_.insert(j);
      }
      chains_.push_back(chain);
      // The distal part: what the hand's last avoidance joint (in chain order) moves.
      size_t last = 0;
      for (size_t k = 0; k < chain.size(); ++k) {
        if (std::find(hand->avoidance_joints.begin(), hand->avoidance_joints.end(), chain[k]) != hand->avoidance_joints.end()) last = k;
      }
      distal_joint_.push_back(chain[last]);
    }
    const std::vector<std::string> camera_chain = Chain(file_.camera.link);
    for (size_t i = 0; i < file_.gaze_joints.size(); ++i) {
      const std::string& j = file_.gaze_joints[i];
      if (locked_.contains(j)) Fail(At("gaze_joints", i), Quote(j) + " is locked (locked_joints)");
      if (!IsMovable(*Joint(j))) Fail(At("gaze_joints", i), Quote(j) + " is a fixed joint");
      if (std::find(camera_chain.begin(), camera_chain.end(), j) == camera_chain.end()) {
        Fail(At("gaze_joints", i), Quote(j) + " does not move the camera link " + file_.camera.link);
      }
      for (size_t h = 0; h < 2; ++h) {
        if (std::find(chains_[h].begin(), chains_[h].end(), j) != chains_[h].end()) {
          Fail(At("gaze_joints", i), Quote(j) + " moves the " + (h == 0 ? "right" : "left") + " hand too");
        }
      }
    }
  }

  std::string Group(const std::string& joint) const {
    if (std::find(file_.gaze_joints.begin(), file_.gaze_joints.end(), joint) != file_.gaze_joints.end()) return "head";
    const bool right = std::find(chains_[0].begin(), chains_[0].end(), joint) != chains_[0].end();
    const bool left = std::find(chains_[1].begin(), chains_[1].end(), joint) != chains_[1].end();
    if (right && !left) return "right_arm";
    if (left && !right) return "left_arm";
    return "torso";
  }

  fs::path ResolveMesh(const std::string& link, int element, const std::string& uri) const {
    const std::string field = "urdf";
    const std::string what = UrdfName() + ": link " + Quote(link) + " collision[" + std::to_string(element) + "] mesh " + Quote(uri);
    fs::path path;
    if (uri.rfind("package://", 0) == 0) {
      const std::string rest = uri.substr(10);
      const size_t slash = rest.find('/');
      const std::string package = rest.substr(0, slash);
      const std::string inner = slash == std::string::npos ? "" : rest.substr(slash + 1);
      if (file_.package_paths.empty()) Fail("package_paths", what + ": a package:// path, but the robot file gives no package_paths");
      std::string tried;
      for (const fs::path& root : file_.package_paths) {
        const fs::path candidate = root / package / inner;
        std::error_code error;
        if (fs::is_regular_file(candidate, error)) return candidate;
        tried += (tried.empty() ? "" : ", ") + candidate.string();
      }
      Fail("package_paths", what + ": not found under any package path (tried " + tried + ")");
    }
    if (uri.rfind("file://", 0) == 0) {
      path = uri.substr(7);
    } else {
      path = uri;
      if (path.is_relative()) path = file_.urdf.parent_path() / path;
    }
    std::error_code error;
    if (!fs::is_regular_file(path, error)) Fail(field, what + ": file " + Quote(path.string()) + " not found");
    return path;
  }

  // The collision elements of one URDF link as primitives in its own frame.
  std::vector<Primitive> FitLink(const urdf::Link& link) {
    std::vector<Primitive> out;
    if (const auto it = file_.link_primitives.find(link.name); it != file_.link_primitives.end()) {
      ElementFit fit;
      fit.link = link.name;
      fit.source = "given";
      fit.enclosed_fraction = 1.0;
      fit.fit_volume = UnionVolume(it->second);
      fit.primitives = static_cast<int>(it->second.size());
      fit.control_link = frames_.at(link.name).control_link;
      report_.fits.push_back(fit);
      return it->second;
    }
    for (size_t e = 0; e < link.collision_array.size(); ++e) {
      const urdf::Collision& c = *link.collision_array[e];
      if (!c.geometry) continue;
      const Isometry3d X_LE = ToIsometry(c.origin);
      ElementFit fit;
      fit.link = link.name;
      fit.element = static_cast<int>(e);
      fit.control_link = frames_.at(link.name).control_link;
      fit.X_CE = frames_.at(link.name).X_CL * X_LE;
      Fit shape;
      std::vector<Vector3d> check;  // in the element frame
      switch (c.geometry->type) {
        case urdf::Geometry::SPHERE: {
          const double r = static_cast<const urdf::Sphere&>(*c.geometry).radius;
          fit.source = "sphere";
          shape.primitives = {Primitive::MakeSphere({Vector3d::Zero(), r})};
          shape.volume = PrimitiveVolume(shape.primitives[0]);
          fit.hull_volume = shape.volume;
          check = {Vector3d(r, 0, 0), Vector3d(-r, 0, 0), Vector3d(0, r, 0), Vector3d(0, -r, 0), Vector3d(0, 0, r), Vector3d(0, 0, -r)};
          break;
        }
        case urdf::Geometry::BOX: {
          const auto& d = static_cast<const urdf::Box&>(*c.geometry).dim;
          const Vector3d size(d.x, d.y, d.z);
          fit.source = "box";
          shape = FitBox(size);
          fit.hull_volume = size.prod();
          for (int i = 0; i < 8; ++i) {
            check.emplace_back(0.5 * size.x() * ((i & 1) ? 1 : -1), 0.5 * size.y() * ((i & 2) ? 1 : -1), 0.5 * size.z() * ((i & 4) ? 1 : -1));
          }
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*c.geometry);
          fit.source = "cylinder";
          shape = FitCylinder(cyl.radius, cyl.length);
          fit.hull_volume = kPi * cyl.radius * cyl.radius * cyl.length;
          for (int k = 0; k < 64; ++k) {
            const double a = 2.0 * kPi * k / 64.0;
            for (const double z : {-0.5 * cyl.length, 0.5 * cyl.length}) {
              check.emplace_back(cyl.radius * std::cos(a), cyl.radius * std::sin(a), z);
            }
          }
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& m = static_cast<const urdf::Mesh&>(*c.geometry);
          fit.source = "mesh";
          const fs::path path = ResolveMesh(link.name, static_cast<int>(e), m.filename);
          fit.mesh = path.string();
          Mesh mesh;
          try {
            mesh = LoadMesh(path);
          } catch (const MeshError& error) {
            Fail("urdf", UrdfName() + ": link " + Quote(link.name) + " collision[" + std::to_string(e) + "] mesh " +
                             Quote(m.filename) + ": " + error.what());
          }
          const Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
          fit.scale = scale;
          for (Vector3d& v : mesh.vertices) v = v.cwiseProduct(scale);
          fit.hull_volume = ConvexHullVolume(mesh.vertices);
          if (fit.hull_volume <= 0.0) {
            report_.warnings.push_back(UrdfName() + ": link " + Quote(link.name) + " collision[" + std::to_string(e) +
                                       "] mesh " + Quote(m.filename) + " is flat or degenerate (hull volume 0): fitted, volume ratio undefined");
          }
          shape = FitMesh(mesh.vertices, mesh.triangles, fit.hull_volume);
          check = std::move(mesh.vertices);
          break;
        }
      }
      fit.vertices = check.size();
      fit.enclosed_fraction = EnclosedFraction(check, shape.primitives);
      fit.fit_volume = shape.volume;
      fit.volume_ratio = fit.hull_volume > 0.0 ? shape.volume / fit.hull_volume : 0.0;
      fit.primitives = static_cast<int>(shape.primitives.size());
      if (fit.enclosed_fraction < 1.0) {
        report_.warnings.push_back(link.name + ": the fit encloses only " + Num(fit.enclosed_fraction) + " of its vertices");
      }
      for (Primitive p : shape.primitives) {
        if (p.radius < kTinyRadius) {
          report_.warnings.push_back(UrdfName() + ": link " + Quote(link.name) + " collision[" + std::to_string(e) + "] (" +
                                     fit.source + ") gives a primitive of radius " + Num(p.radius) +
                                     " m: degenerate geometry? kept");
        }
        p.a = X_LE * p.a;
        p.b = X_LE * p.b;
        out.push_back(p);
      }
      report_.fits.push_back(fit);
    }
    return out;
  }

  // One segment per link with collision geometry; a link behind a fixed URDF joint joins its
  // parent's segment (locked joints keep theirs: a locked leg stays thigh, shin, foot).
  void BuildSegments() {
    std::vector<const urdf::Link*> links;
    std::vector<urdf::LinkSharedPtr> all;
    urdf_->getLinks(all);
    // Visit in tree order (frames_ was filled depth-first), so that segment order follows the tree.
    for (const LinkFrame& f : report_.link_frames) links.push_back(Link(f.link));
    for (const urdf::Link* link : links) {
      std::string owner = link->name;
      for (const urdf::Link* l = link; l->parent_joint && l->parent_joint->type == urdf::Joint::FIXED;) {
        l = Link(l->parent_joint->parent_link_name);
        owner = l->name;
      }
      segment_of_[link->name] = owner;
      const bool has_collision = !link->collision_array.empty() || file_.link_primitives.contains(link->name);
      if (!has_collision) {
        if (!link->visual_array.empty()) {
          report_.warnings.push_back(UrdfName() + ": link " + Quote(link->name) +
                                     " has visual but no collision geometry: nothing of it is avoided");
        }
        continue;
      }
      const std::vector<Primitive> local = FitLink(*link);
      if (local.empty()) continue;
      const LinkFrame& frame = frames_.at(link->name);
      auto it = std::find_if(segments_.begin(), segments_.end(), [&](const auto& s) { return s.name == owner; });
      if (it == segments_.end()) {
        segments_.push_back({owner, frame.control_link, {}});
        it = segments_.end() - 1;
      }
      for (Primitive p : local) {
        p.a = frame.X_CL * p.a;
        p.b = frame.X_CL * p.b;
        it->primitives.push_back(p);
      }
      report_.segment_links[owner].push_back(link->name);
    }
    // Segment adjacency: some URDF joint connects a link of one with a link of the other.
    for (const LinkFrame& f : report_.link_frames) {
      const urdf::Link* link = Link(f.link);
      if (!link->parent_joint) continue;
      const std::string a = segment_of_.at(link->name), b = segment_of_.at(link->parent_joint->parent_link_name);
      if (a != b) adjacent_.insert(Canonical(a, b));
    }
  }

  double VelocityLimit(const urdf::Joint& joint, const std::string& group) {
    const double urdf_v = joint.limits ? joint.limits->velocity : 0.0;
    if (const auto it = file_.velocity_limits.find(joint.name); it != file_.velocity_limits.end()) return it->second;
    const SpeedCaps caps;
    const double cap = joint.type == urdf::Joint::PRISMATIC ? caps.prismatic
                       : group == "head"                     ? caps.head
                       : group == "torso"                    ? caps.torso
                                                             : caps.arm;
    const double used = urdf_v > 0.0 ? std::min(urdf_v, cap) : cap;
    if (used != urdf_v) report_.velocity_caps.push_back({joint.name, urdf_v, used});
    return used;
  }

  // The one place the robot file's roles become the model's: joint roles, end-effectors, the
  // camera and the torso, and B's heel joints.
  control::RobotDescription Describe() {
    control::RobotDescription d;
    d.name = file_.name.empty() ? urdf_->getName() : file_.name;
    d.base = kBaseLink;
    d.upper_body = frames_.at(file_.torso_links[0]).control_link;
    report_.base_height = file_.base_height.value_or(root_height_from_srdf_);
    const SpeedCaps caps;
    auto heel = [&](const char* name, const char* parent, JointType type, const Vector3d& axis, double velocity) {
      JointDescription j;
      j.name = name;
      j.parent = parent;
      j.type = type;
      j.axis = axis;
      j.lower = -50.0;  // the native model's "anywhere in the lab"
      j.upper = 50.0;
      j.velocity = velocity;
      j.centre = 0.0;
      j.group = "heel";
      j.role = control::JointRole::kBase;
      d.joints.push_back(j);
    };
    heel(kHeelJoints[0], "", JointType::kPrismatic, Vector3d::UnitX(), caps.heel_translation);
    d.joints.back().origin_xyz = Vector3d(0, 0, report_.base_height);
    heel(kHeelJoints[1], kHeelJoints[0], JointType::kPrismatic, Vector3d::UnitY(), caps.heel_translation);
    heel(kHeelJoints[2], kHeelJoints[1], JointType::kRevolute, Vector3d::UnitZ(), caps.heel_rotation);
    for (const Movable& m : movable_) {
      const urdf::Joint& joint = *m.joint;
      JointDescription j;
      j.name = joint.name;
      j.parent = m.parent;
      j.type = joint.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
      j.axis = Vector3d(joint.axis.x, joint.axis.y, joint.axis.z);
      j.origin_xyz = m.X_PJ.translation();
      j.origin_rpy = RpyFromRotation(m.X_PJ.linear());
      std::tie(j.lower, j.upper) = Limits(joint);
      if (joint.type == urdf::Joint::CONTINUOUS) report_.continuous_joints.push_back(joint.name);
      j.group = Group(joint.name);
      j.role = j.group == "head" ? control::JointRole::kGaze : j.group == "torso" ? control::JointRole::kBody : control::JointRole::kLimb;
      j.velocity = VelocityLimit(joint, j.group);
      j.rest = Rest(joint);
      j.centre = j.rest;  // the robot's own rest posture is its comfortable one
      j.avoidance = avoidance_.contains(joint.name);
      d.joints.push_back(j);
    }
    d.segments = segments_;
    auto point = [&](const char* name, const std::string& link, const Vector3d& p_LP) {
      const LinkFrame& f = frames_.at(link);
      d.points.push_back({name, f.control_link, f.X_CL * p_LP});
    };
    point("r_hand_tip", file_.right.link, file_.right.tip_xyz);
    point("l_hand_tip", file_.left.link, file_.left.tip_xyz);
    point("camera", file_.camera.link, file_.camera.xyz);
    report_.optical_axis_L = frames_.at(file_.camera.link).X_CL.linear() * RotationFromRpy(file_.camera.rpy) * Vector3d::UnitZ();
    d.end_effectors = {{"right", "r_hand_tip", {}}, {"left", "l_hand_tip", {}}};
    d.camera = {"camera", report_.optical_axis_L};
    // Contact goals rest on the torso links' segments; a URDF link's x is forward (REP 103).
    for (const std::string& link : file_.torso_links) {
      const std::string& control_link = frames_.at(link).control_link;
      for (const control::SegmentDescription& s : segments_) {
        if (s.parent == control_link && std::find(d.torso.segments.begin(), d.torso.segments.end(), s.name) == d.torso.segments.end()) {
          d.torso.segments.push_back(s.name);
        }
      }
    }
    d.torso.forward_U = frames_.at(file_.torso_links[0]).X_CL.linear() * Vector3d::UnitX();
    d.pair_selection = control::PairSelection::kListed;
    for (const auto& [key, value] : file_.parameters) {
      if (key == "d_a") d.parameters.d_a = value;
      if (key == "d_b") d.parameters.d_b = value;
      if (key == "k") d.parameters.k = value;
    }
    for (const auto& [key, value] : file_.gains) d.parameters.gains[key] = value;
    return d;
  }

  // The collision matrix over all segments, then the controller's pairs: each hand's distal
  // segments against every segment the matrix keeps (the arm's segment first).
  void FinishPairs(control::RobotDescription& d) {
    const control::RobotModel model = Validated(d);
    CollisionMatrixInput input;
    input.adjacent = adjacent_;
    if (srdf_) {
      for (const auto& [a, b] : srdf_->disabled) {
        const auto ia = segment_of_.find(a), ib = segment_of_.find(b);
        if (ia == segment_of_.end() || ib == segment_of_.end()) continue;  // links of another URDF variant
        srdf_link_pairs_.insert(Canonical(a, b));
      }
      // A merged segment pair is disabled only when every pair of their links is.
      for (size_t s = 0; s < segments_.size(); ++s) {
        for (size_t t = s + 1; t < segments_.size(); ++t) {
          bool all = true;
          for (const std::string& la : report_.segment_links.at(segments_[s].name)) {
            for (const std::string& lb : report_.segment_links.at(segments_[t].name)) {
              all = all && srdf_link_pairs_.contains(Canonical(la, lb));
            }
          }
          if (all) input.srdf_disabled.insert(Canonical(segments_[s].name, segments_[t].name));
        }
      }
    } else {
      input.sample = true;
      input.samples = file_.collision_samples;
      input.seed = file_.collision_seed;
    }
    report_.matrix = ComputeCollisionMatrix(model, input);
    std::set<NamePair> active;
    for (const auto& [a, b] : report_.matrix.active) active.insert(Canonical(a, b));
    std::set<NamePair> listed;
    for (size_t h = 0; h < 2; ++h) {
      const int distal = model.JointIndex(distal_joint_[h]);
      for (const control::Segment& arm : model.segments()) {
        if (!model.Moves(distal, arm.link)) continue;
        for (const control::Segment& other : model.segments()) {
          const NamePair key = Canonical(arm.name, other.name);
          if (&arm == &other || !active.contains(key) || listed.contains(key)) continue;
          if (model.Moves(distal, other.link)) continue;  // the same limb's own distal part
          listed.insert(key);
          d.pairs.emplace_back(arm.name, other.name);
        }
      }
    }
    if (d.pairs.empty()) {
      report_.warnings.push_back("no collision pair left for the hands: the controller has nothing to avoid");
    }
  }

  control::RobotModel Validated(const control::RobotDescription& d) const {
    try {
      return control::RobotModel(d);
    } catch (const control::ModelError& e) {
      throw RobotFileError(file_.file.string() + ": the imported model is invalid: " + e.what());
    }
  }

  struct Movable {
    const urdf::Joint* joint;
    std::string parent;  // model link
    Isometry3d X_PJ;     // joint frame in the parent model link at q = 0
  };

  const RobotFile& file_;
  urdf::ModelInterfaceSharedPtr urdf_;
  urdf::LinkConstSharedPtr root_;
  std::optional<Srdf> srdf_;
  std::set<std::string> locked_;
  std::map<std::string, double> rest_;
  double root_height_from_srdf_ = 0.0;
  std::map<std::string, LinkFrame> frames_;
  std::map<std::string, std::string> parent_joint_;  // model joint -> its parent model link
  std::vector<Movable> movable_;
  std::vector<std::vector<std::string>> chains_;  // right, left
  std::vector<std::string> distal_joint_;         // right, left
  std::set<std::string> avoidance_;
  std::vector<control::SegmentDescription> segments_;
  std::map<std::string, std::string> segment_of_;  // URDF link -> segment
  std::set<NamePair> adjacent_;
  std::set<NamePair> srdf_link_pairs_;
  ImportReport report_;
};

}  // namespace

ImportedRobot ImportRobot(const RobotFile& file) { return Importer(file).Run(); }

ImportedRobot ImportRobot(const std::filesystem::path& robot_file) { return ImportRobot(ReadRobotFile(robot_file)); }

}  // namespace pointguard::robot_model
