#include "pointguard/robot_model/robot_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace pointguard::robot_model {
namespace {

namespace fs = std::filesystem;

std::string Text(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a sequence";
  return "a map";
}

class Reader {
 public:
  explicit Reader(RobotFile& out) : out_(out) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
    std::string where = out_.file.string();
    if (node.IsDefined() && node.Mark().line >= 0) where += ":" + std::to_string(node.Mark().line + 1);
    throw RobotFileError(where + ": " + field + ": " + what);
  }

  void Remember(const YAML::Node& node, const std::string& field) {
    if (node.IsDefined() && node.Mark().line >= 0) out_.lines.emplace(field, node.Mark().line + 1);
  }

  void ExpectMap(const YAML::Node& node, const std::string& field, std::initializer_list<const char*> keys) {
    if (!node.IsMap()) Fail(node, field.empty() ? "document" : field, "expected a map, got " + Text(node));
    Remember(node, field);
    const std::set<std::string> allowed(keys.begin(), keys.end());
    std::set<std::string> seen;
    for (const auto& entry : node) {
      const std::string key = entry.first.Scalar();
      const std::string path = field.empty() ? key : field + "." + key;
      if (!seen.insert(key).second) Fail(entry.first, path, "given twice");
      if (!allowed.contains(key)) Fail(entry.first, path, "unknown field");
    }
  }

  YAML::Node Required(const YAML::Node& map, const std::string& field, const char* key) {
    const YAML::Node node = map[key];
    const std::string path = field.empty() ? std::string(key) : field + "." + key;
    if (!node) Fail(map, path, "missing");
    return node;
  }

  std::string String(const YAML::Node& node, const std::string& field) {
    if (!node.IsScalar()) Fail(node, field, "expected a name, got " + Text(node));
    Remember(node, field);
    return node.Scalar();
  }

  double Number(const YAML::Node& node, const std::string& field) {
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) {
      Fail(node, field, "expected a number, got " + Text(node));
    }
    if (!std::isfinite(value)) Fail(node, field, Text(node) + " is not finite");
    Remember(node, field);
    return value;
  }

  Eigen::Vector3d Vector(const YAML::Node& node, const std::string& field) {
    if (!node.IsSequence() || node.size() != 3) Fail(node, field, "expected [x, y, z], got " + Text(node));
    Remember(node, field);
    Eigen::Vector3d v;
    for (size_t k = 0; k < 3; ++k) v[static_cast<Eigen::Index>(k)] = Number(node[k], field + "[" + std::to_string(k) + "]");
    return v;
  }

  std::vector<std::string> Names(const YAML::Node& node, const std::string& field) {
    if (!node.IsSequence()) Fail(node, field, "expected a list of names, got " + Text(node));
    Remember(node, field);
    std::vector<std::string> names;
    for (size_t i = 0; i < node.size(); ++i) {
      const std::string name = String(node[i], field + "[" + std::to_string(i) + "]");
      for (const std::string& earlier : names) {
        if (earlier == name) Fail(node[i], field + "[" + std::to_string(i) + "]", "'" + name + "' is listed twice");
      }
      names.push_back(name);
    }
    return names;
  }

  fs::path Path(const YAML::Node& node, const std::string& field) {
    const std::string text = String(node, field);
    if (text.empty()) Fail(node, field, "an empty path");
    const fs::path p(text);
    return p.is_absolute() ? p : out_.file.parent_path() / p;
  }

  void Read(const YAML::Node& root) {
    ExpectMap(root, "", {"name", "urdf", "srdf", "package_paths", "rest", "rest_joints", "locked_joints", "hands", "camera",
                         "gaze_joints", "torso_links", "parameters", "velocity_limits", "joint_limits",
                         "primitives", "base_height", "collision_samples", "collision_seed"});
    if (const YAML::Node n = root["name"]) out_.name = String(n, "name");
    out_.urdf = Path(Required(root, "", "urdf"), "urdf");
    if (const YAML::Node n = root["srdf"]) out_.srdf = Path(n, "srdf");
    if (const YAML::Node n = root["package_paths"]) {
      if (!n.IsSequence()) Fail(n, "package_paths", "expected a list of directories, got " + Text(n));
      Remember(n, "package_paths");
      for (size_t i = 0; i < n.size(); ++i) {
        out_.package_paths.push_back(Path(n[i], "package_paths[" + std::to_string(i) + "]"));
      }
    }
    if (const YAML::Node n = root["rest"]) {
      Remember(n, "rest");
      if (n.IsScalar()) {
        out_.rest_state = n.Scalar();
      } else if (n.IsMap()) {
        for (const auto& entry : n) {
          const std::string joint = entry.first.Scalar();
          out_.rest_joints[joint] = Number(entry.second, "rest." + joint);
        }
      } else {
        Fail(n, "rest", "expected an SRDF group_state name or a map {joint: value}, got " + Text(n));
      }
    }
    if (const YAML::Node n = root["rest_joints"]) {
      Remember(n, "rest_joints");
      if (!n.IsMap()) Fail(n, "rest_joints", "expected a map {joint: value}, got " + Text(n));
      for (const auto& entry : n) {
        const std::string joint = entry.first.Scalar();
        out_.rest_overrides[joint] = Number(entry.second, "rest_joints." + joint);
      }
    }
    if (const YAML::Node n = root["locked_joints"]) out_.locked_joints = Names(n, "locked_joints");
    const YAML::Node hands = Required(root, "", "hands");
    ExpectMap(hands, "hands", {"right", "left"});
    ReadHand(Required(hands, "hands", "right"), "hands.right", out_.right);
    ReadHand(Required(hands, "hands", "left"), "hands.left", out_.left);
    ReadCamera(Required(root, "", "camera"));
    out_.gaze_joints = Names(Required(root, "", "gaze_joints"), "gaze_joints");
    out_.torso_links = Names(Required(root, "", "torso_links"), "torso_links");
    if (out_.torso_links.empty()) Fail(root["torso_links"], "torso_links", "needs at least one link");
    if (const YAML::Node n = root["parameters"]) {
      ExpectMap(n, "parameters", {"d_a", "d_b", "k", "gains"});
      for (const char* key : {"d_a", "d_b", "k"}) {
        if (const YAML::Node v = n[key]) out_.parameters[key] = Number(v, std::string("parameters.") + key);
      }
      if (const YAML::Node gains = n["gains"]) {
        if (!gains.IsMap()) Fail(gains, "parameters.gains", "expected a map, got " + Text(gains));
        for (const auto& entry : gains) {
          out_.gains[entry.first.Scalar()] = Number(entry.second, "parameters.gains." + entry.first.Scalar());
        }
      }
    }
    if (const YAML::Node n = root["velocity_limits"]) {
      if (!n.IsMap()) Fail(n, "velocity_limits", "expected a map {joint: speed}, got " + Text(n));
      Remember(n, "velocity_limits");
      for (const auto& entry : n) {
        const std::string field = "velocity_limits." + entry.first.Scalar();
        const double v = Number(entry.second, field);
        if (!(v > 0.0)) Fail(entry.second, field, Text(entry.second) + " is not positive");
        out_.velocity_limits[entry.first.Scalar()] = v;
      }
    }
    if (const YAML::Node n = root["joint_limits"]) {
      if (!n.IsMap()) Fail(n, "joint_limits", "expected a map {joint: [lower, upper]}, got " + Text(n));
      Remember(n, "joint_limits");
      for (const auto& entry : n) {
        const std::string field = "joint_limits." + entry.first.Scalar();
        if (!entry.second.IsSequence() || entry.second.size() != 2) {
          Fail(entry.second, field, "expected [lower, upper], got " + Text(entry.second));
        }
        const double lo = Number(entry.second[0], field + "[0]");
        const double hi = Number(entry.second[1], field + "[1]");
        if (!(lo <= hi)) Fail(entry.second, field, "lower " + Text(entry.second[0]) + " is above upper " + Text(entry.second[1]));
        out_.joint_limits[entry.first.Scalar()] = {lo, hi};
      }
    }
    if (const YAML::Node n = root["primitives"]) ReadPrimitives(n);
    if (const YAML::Node n = root["base_height"]) out_.base_height = Number(n, "base_height");
    if (const YAML::Node n = root["collision_samples"]) {
      const double v = Number(n, "collision_samples");
      if (!(v >= 1.0 && v <= 1e7 && v == std::floor(v))) Fail(n, "collision_samples", Text(n) + " is not a count in [1, 1e7]");
      out_.collision_samples = static_cast<int>(v);
    }
    if (const YAML::Node n = root["collision_seed"]) {
      const double v = Number(n, "collision_seed");
      if (!(v >= 0.0 && v < 4294967296.0 && v == std::floor(v))) Fail(n, "collision_seed", Text(n) + " is not a seed");
      out_.collision_seed = static_cast<unsigned>(v);
    }
  }

 private:
  void ReadHand(const YAML::Node& node, const std::string& field, HandSpec& hand) {
    ExpectMap(node, field, {"link", "tip_xyz", "avoidance_joints"});
    hand.line = node.Mark().line + 1;
    hand.link = String(Required(node, field, "link"), field + ".link");
    hand.tip_xyz = Vector(Required(node, field, "tip_xyz"), field + ".tip_xyz");
    hand.avoidance_joints = Names(Required(node, field, "avoidance_joints"), field + ".avoidance_joints");
    if (hand.avoidance_joints.empty()) {
      Fail(node["avoidance_joints"], field + ".avoidance_joints", "needs at least one joint");
    }
  }

  void ReadCamera(const YAML::Node& node) {
    ExpectMap(node, "camera", {"link", "xyz", "rpy", "baseline"});
    out_.camera.line = node.Mark().line + 1;
    out_.camera.link = String(Required(node, "camera", "link"), "camera.link");
    if (const YAML::Node n = node["xyz"]) out_.camera.xyz = Vector(n, "camera.xyz");
    if (const YAML::Node n = node["rpy"]) out_.camera.rpy = Vector(n, "camera.rpy");
    const YAML::Node b = Required(node, "camera", "baseline");
    out_.camera.baseline = Number(b, "camera.baseline");
    if (!(out_.camera.baseline > 0.0)) Fail(b, "camera.baseline", Text(b) + " is not positive");
  }

  // primitives: {LINK: [{type: sphere, center, radius} | {type: capsule, a, b, radius}, ...]}
  void ReadPrimitives(const YAML::Node& node) {
    if (!node.IsMap()) Fail(node, "primitives", "expected a map {link: [primitives]}, got " + Text(node));
    Remember(node, "primitives");
    for (const auto& entry : node) {
      const std::string link = entry.first.Scalar();
      const std::string field = "primitives." + link;
      if (!entry.second.IsSequence() || entry.second.size() == 0) {
        Fail(entry.second, field, "expected a non-empty list of spheres and capsules, got " + Text(entry.second));
      }
      Remember(entry.second, field);
      std::vector<control::Primitive>& list = out_.link_primitives[link];
      for (size_t k = 0; k < entry.second.size(); ++k) {
        const YAML::Node p = entry.second[k];
        const std::string pfield = field + "[" + std::to_string(k) + "]";
        if (!p.IsMap()) Fail(p, pfield, "expected a map, got " + Text(p));
        const std::string type = String(Required(p, pfield, "type"), pfield + ".type");
        control::Primitive primitive;
        if (type == "sphere") {
          ExpectMap(p, pfield, {"type", "center", "radius"});
          primitive.kind = control::Primitive::Kind::kSphere;
          primitive.a = primitive.b = Vector(Required(p, pfield, "center"), pfield + ".center");
        } else if (type == "capsule") {
          ExpectMap(p, pfield, {"type", "a", "b", "radius"});
          primitive.kind = control::Primitive::Kind::kCapsule;
          primitive.a = Vector(Required(p, pfield, "a"), pfield + ".a");
          primitive.b = Vector(Required(p, pfield, "b"), pfield + ".b");
        } else {
          Fail(p["type"], pfield + ".type", "'" + type + "' is neither sphere nor capsule");
        }
        const YAML::Node r = Required(p, pfield, "radius");
        primitive.radius = Number(r, pfield + ".radius");
        if (!(primitive.radius > 0.0)) Fail(r, pfield + ".radius", Text(r) + " is not positive");
        list.push_back(primitive);
      }
    }
  }

  RobotFile& out_;
};

YAML::Node LoadYaml(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RobotFileError(file.string() + ": cannot open the robot file");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw RobotFileError(file.string() + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                         ": " + e.msg);
  }
}

}  // namespace

std::string RobotFile::Where(const std::string& field) const {
  std::string path = field;
  while (!path.empty()) {
    if (const auto it = lines.find(path); it != lines.end()) return file.string() + ":" + std::to_string(it->second) + ": " + field + ": ";
    const size_t cut = path.find_last_of(".[");
    path = path.substr(0, cut == std::string::npos ? 0 : cut);
  }
  return file.string() + ": " + field + ": ";
}

RobotFile ReadRobotFile(const fs::path& file) {
  RobotFile out;
  out.file = file;
  Reader(out).Read(LoadYaml(file));
  return out;
}

bool IsRobotFile(const fs::path& file) {
  const YAML::Node root = LoadYaml(file);
  return root.IsMap() && root["urdf"];
}

}  // namespace pointguard::robot_model
