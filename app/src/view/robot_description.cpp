#include "pointguard/app/view/robot_description.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "pointguard/app/record/log_row.h"
#include "pointguard/control/distance.h"
#include "pointguard/robot_sim/head_rig.h"

namespace pointguard::app::view {
namespace {

std::string Number(double value) {
  char text[32];
  return std::string(text, FormatExactDouble(value == 0.0 ? 0.0 : value, text));  // no "-0"
}

std::string Triple(const Eigen::Vector3d& v) { return Number(v.x()) + " " + Number(v.y()) + " " + Number(v.z()); }

std::string Escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Origin(const Eigen::Isometry3d& X) {
  return "<origin xyz=\"" + Triple(X.translation()) + "\" rpy=\"" + Triple(RollPitchYaw(X.linear())) + "\"/>";
}

// Visual and collision elements of one shape at X_LG in its link.
void Shape(std::ostringstream& out, const Eigen::Isometry3d& X_LG, const std::string& geometry,
           const char* material) {
  out << "    <visual>" << Origin(X_LG) << "<geometry>" << geometry << "</geometry><material name=\"" << material
      << "\"/></visual>\n";
  out << "    <collision>" << Origin(X_LG) << "<geometry>" << geometry << "</geometry></collision>\n";
}

void Primitive(std::ostringstream& out, const control::Primitive& p, const char* material) {
  const std::string sphere = "<sphere radius=\"" + Number(p.radius) + "\"/>";
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p.a;
  Shape(out, X, sphere, material);
  const Eigen::Vector3d axis = p.b - p.a;
  if (p.kind != control::Primitive::Kind::kCapsule || axis.norm() < 1e-12) return;
  X.translation() = p.b;
  Shape(out, X, sphere, material);
  // URDF cylinders run along their z axis, centred on their origin.
  X.translation() = 0.5 * (p.a + p.b);
  X.linear() = control::RotationFromZ(axis);
  Shape(out, X, "<cylinder radius=\"" + Number(p.radius) + "\" length=\"" + Number(axis.norm()) + "\"/>", material);
}

// Hands dark, the rest light, as the renderer draws them: the names say which is which.
const char* MaterialOf(std::string_view segment) {
  return segment.find("hand") != std::string_view::npos ? "pointguard_dark" : "pointguard_light";
}

}  // namespace

Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R) {
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cos_pitch);  // well conditioned at +-90 degrees, unlike asin
  if (cos_pitch < 1e-10) {  // gimbal lock: roll and yaw turn about one axis; roll = 0
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

std::optional<CameraMount> HeadCameraMount(const control::RobotModel& model) {
  const int point = model.camera().point;
  if (point < 0) return std::nullopt;
  const control::BodyPoint& camera = model.points()[static_cast<std::size_t>(point)];
  const Eigen::Vector3d& axis_L = model.camera().optical_axis_L;
  return CameraMount{camera.link, robot_sim::HeadToLeftCamera(camera.p_LP, axis_L), robot_sim::HeadToRightCamera(camera.p_LP, axis_L)};
}

CameraMount FixedCameraMount(const control::RobotModel& model, const calibration::StereoRig& rig) {
  return CameraMount{model.base_link(), rig.X_BC0, rig.X_BC1};
}

std::string LinkFrame(const control::RobotModel& model, int link) {
  return link == control::kWorld ? std::string(kWorldFrame) : model.joint(link).name;
}

std::vector<FixedFrame> FixedFrames(const control::RobotModel& model, const std::optional<CameraMount>& cameras) {
  std::set<std::string, std::less<>> taken{std::string(kWorldFrame)};
  for (const control::Joint& joint : model.joints()) taken.insert(joint.name);
  std::vector<FixedFrame> frames;
  auto add = [&](std::string_view name, int link, const Eigen::Isometry3d& X_LF) {
    if (!taken.insert(std::string(name)).second) return;
    frames.push_back({std::string(name), LinkFrame(model, link), X_LF});
  };
  add(kBaseFrame, model.base_link(), Eigen::Isometry3d::Identity());
  for (const control::BodyPoint& point : model.points()) {
    Eigen::Isometry3d X_LP = Eigen::Isometry3d::Identity();
    X_LP.translation() = point.p_LP;
    add(point.name, point.link, X_LP);
  }
  if (cameras) {
    add(kLeftCameraFrame, cameras->link, cameras->X_LC0);
    add(kRightCameraFrame, cameras->link, cameras->X_LC1);
  }
  return frames;
}

std::string RobotUrdf(const control::RobotModel& model, const std::vector<FixedFrame>& fixed) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n";
  out << "<!-- pointguard: model '" << Escaped(model.name())
      << "' as its controller sees it: one link per joint, the collision segments' spheres and capsules "
         "(cylinder + two spheres) -->\n";
  out << "<robot name=\"" << Escaped(model.name()) << "\">\n";
  out << "  <material name=\"pointguard_light\"><color rgba=\"0.85 0.85 0.82 1\"/></material>\n";
  out << "  <material name=\"pointguard_dark\"><color rgba=\"0.25 0.25 0.28 1\"/></material>\n";
  auto link = [&](int index) {
    const std::string name = LinkFrame(model, index);
    std::ostringstream body;
    for (const control::Segment& segment : model.segments()) {
      if (segment.link != index) continue;
      for (const control::Primitive& p : segment.primitives) Primitive(body, p, MaterialOf(segment.name));
    }
    const std::string geometry = body.str();
    if (geometry.empty()) {
      out << "  <link name=\"" << Escaped(name) << "\"/>\n";
    } else {
      out << "  <link name=\"" << Escaped(name) << "\">\n" << geometry << "  </link>\n";
    }
  };
  link(control::kWorld);
  std::set<std::string, std::less<>> joint_names;
  for (int j = 0; j < model.num_joints(); ++j) {
    const control::Joint& joint = model.joint(j);
    joint_names.insert(joint.name);
    link(j);
    out << "  <joint name=\"" << Escaped(joint.name) << "\" type=\""
        << (joint.type == control::JointType::kRevolute ? "revolute" : "prismatic") << "\">"
        << "<parent link=\"" << Escaped(LinkFrame(model, joint.parent)) << "\"/><child link=\"" << Escaped(joint.name)
        << "\"/>" << Origin(joint.X_PJ0) << "<axis xyz=\"" << Triple(joint.axis) << "\"/><limit lower=\""
        << Number(joint.lower) << "\" upper=\"" << Number(joint.upper) << "\" effort=\"0\" velocity=\""
        << Number(joint.velocity) << "\"/></joint>\n";
  }
  for (const FixedFrame& frame : fixed) {
    std::string joint = frame.name + "_fixed";
    while (!joint_names.insert(joint).second) joint += "_";
    out << "  <link name=\"" << Escaped(frame.name) << "\"/>\n";
    out << "  <joint name=\"" << Escaped(joint) << "\" type=\"fixed\"><parent link=\"" << Escaped(frame.parent)
        << "\"/><child link=\"" << Escaped(frame.name) << "\"/>" << Origin(frame.X_PF) << "</joint>\n";
  }
  out << "</robot>\n";
  return out.str();
}

}  // namespace pointguard::app::view
