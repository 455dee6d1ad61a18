#include "pointguard/robot_sim/robot_model_file.h"

#include "pointguard/robot_model/import.h"
#include "pointguard/robot_model/robot_file.h"

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unistd.h>
#include <vector>

#include "pointguard/calibration/yaml_merge_keys.h"

namespace pointguard::robot_sim {
namespace {

using control::JointDescription;
using control::JointRole;
using control::JointType;
using control::PairSelection;
using control::PointDescription;
using control::Primitive;
using control::RobotDescription;
using control::SegmentDescription;

// Walks the YAML tree, remembering the line of every field it reads so that the model's own
// validation errors, which name field paths, can be located in the file too.
class RobotYamlReader {
 public:
  explicit RobotYamlReader(std::string_view source) : source_(source) {}

  RobotDescription Read(const YAML::Node& root) {
    RobotDescription d;
    ExpectMap(root, "", {"name", "base", "upper_body", "parameters", "joints", "segments", "points",
                         "collision_pairs", "end_effectors", "camera", "torso"});
    d.name = String(Required(root, "", "name"), "name");
    d.base = String(Required(root, "", "base"), "base");
    d.upper_body = String(Required(root, "", "upper_body"), "upper_body");
    if (const YAML::Node p = root["parameters"]) ReadParameters(p, d.parameters);
    const YAML::Node joints = Sequence(Required(root, "", "joints"), "joints");
    for (size_t i = 0; i < joints.size(); ++i) d.joints.push_back(ReadJoint(joints[i], Index("joints", i)));
    const YAML::Node segments = Sequence(Required(root, "", "segments"), "segments");
    for (size_t i = 0; i < segments.size(); ++i) {
      d.segments.push_back(ReadSegment(segments[i], Index("segments", i)));
    }
    if (const YAML::Node points = root["points"]) {
      Sequence(points, "points");
      for (size_t i = 0; i < points.size(); ++i) d.points.push_back(ReadPoint(points[i], Index("points", i)));
    }
    if (const YAML::Node pairs = root["collision_pairs"]) ReadPairs(pairs, d);
    if (const YAML::Node ees = root["end_effectors"]) {
      Sequence(ees, "end_effectors");
      for (size_t i = 0; i < ees.size(); ++i) d.end_effectors.push_back(ReadEndEffector(ees[i], Index("end_effectors", i)));
    }
    if (const YAML::Node camera = root["camera"]) {
      ExpectMap(camera, "camera", {"point", "optical_axis"});
      d.camera.point = String(Required(camera, "camera", "point"), "camera.point");
      if (const YAML::Node axis = camera["optical_axis"]) d.camera.optical_axis_L = Vector(axis, "camera.optical_axis");
    }
    if (const YAML::Node torso = root["torso"]) {
      ExpectMap(torso, "torso", {"segments", "forward"});
      if (const YAML::Node torso_segments = torso["segments"]) {
        Sequence(torso_segments, "torso.segments");
        for (size_t k = 0; k < torso_segments.size(); ++k) {
          d.torso.segments.push_back(String(torso_segments[k], Index("torso.segments", k)));
        }
      }
      if (const YAML::Node forward = torso["forward"]) d.torso.forward_U = Vector(forward, "torso.forward");
    }
    return d;
  }

  // "source:line: message" for a message that starts with a field path.
  std::string Locate(const std::string& message) const {
    std::string path = message.substr(0, message.find(": "));
    while (!path.empty()) {
      if (const auto it = lines_.find(path); it != lines_.end()) {
        return source_ + ":" + std::to_string(it->second) + ": " + message;
      }
      const size_t cut = path.find_last_of(".[");
      path = path.substr(0, cut == std::string::npos ? 0 : cut);
    }
    return source_ + ": " + message;
  }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& path, const std::string& what) const {
    std::string where = source_;
    if (node.IsDefined() && node.Mark().line >= 0) where += ":" + std::to_string(node.Mark().line + 1);
    throw RobotModelFileError(where + ": " + path + ": " + what);
  }

 private:
  static std::string Index(const std::string& field, size_t i) { return field + "[" + std::to_string(i) + "]"; }
  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  void Remember(const YAML::Node& node, const std::string& path) {
    if (node.Mark().line >= 0) lines_.emplace(path, node.Mark().line + 1);
  }

  static std::string Text(const YAML::Node& node) {
    if (node.IsScalar()) return calibration::QuoteYamlScalar(node.Scalar());
    if (node.IsSequence()) return "a sequence";
    if (node.IsMap()) return "a map";
    return "nothing";
  }

  void ExpectMap(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> keys) {
    if (!node.IsMap()) Fail(node, path.empty() ? "document" : path, "expected a map, got " + Text(node));
    Remember(node, path);
    const std::set<std::string> allowed(keys.begin(), keys.end());
    std::set<std::string> seen;  // YAML parsers keep the last of two equal keys
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) Fail(entry.first, path.empty() ? "document" : path, "a key that is not a plain name");
      const std::string key = entry.first.Scalar();
      if (!seen.insert(key).second) Fail(entry.first, Join(path, key), "given twice");
      if (!allowed.contains(key)) Fail(entry.first, Join(path, key), "unknown field");
    }
  }

  YAML::Node Required(const YAML::Node& map, const std::string& path, const char* key) {
    const YAML::Node node = map[key];
    if (!node) Fail(map, Join(path, key), "missing");
    return node;
  }

  YAML::Node Sequence(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence()) Fail(node, path, "expected a sequence, got " + Text(node));
    Remember(node, path);
    return node;
  }

  std::string String(const YAML::Node& node, const std::string& path) {
    if (node.IsNull()) {
      Remember(node, path);
      return "";
    }
    if (!node.IsScalar()) Fail(node, path, "expected a string, got " + Text(node));
    Remember(node, path);
    return node.Scalar();
  }

  double Number(const YAML::Node& node, const std::string& path) {
    Remember(node, path);
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) {
      Fail(node, path, "expected a number, got " + Text(node));
    }
    return value;
  }

  bool Bool(const YAML::Node& node, const std::string& path) {
    Remember(node, path);
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      Fail(node, path, "expected true or false, got " + Text(node));
    }
    return value;
  }

  Eigen::Vector3d Vector(const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence() || node.size() != 3) Fail(node, path, "expected [x, y, z], got " + Text(node));
    Remember(node, path);
    Eigen::Vector3d v;
    for (size_t k = 0; k < 3; ++k) v[static_cast<Eigen::Index>(k)] = Number(node[k], Index(path, k));
    return v;
  }

  void ReadParameters(const YAML::Node& node, control::ControlParameters& p) {
    ExpectMap(node, "parameters", {"d_a", "d_b", "k", "gains"});
    if (const YAML::Node n = node["d_a"]) p.d_a = Number(n, "parameters.d_a");
    if (const YAML::Node n = node["d_b"]) p.d_b = Number(n, "parameters.d_b");
    if (const YAML::Node n = node["k"]) p.k = Number(n, "parameters.k");
    if (const YAML::Node gains = node["gains"]) {
      if (!gains.IsMap()) Fail(gains, "parameters.gains", "expected a map, got " + Text(gains));
      for (const auto& entry : gains) {
        const std::string key = entry.first.Scalar();
        p.gains[key] = Number(entry.second, "parameters.gains." + key);
      }
    }
  }

  JointDescription ReadJoint(const YAML::Node& node, const std::string& path) {
    ExpectMap(node, path, {"name", "parent", "type", "axis", "origin", "limits", "rest", "centre", "group",
                           "role", "avoidance"});
    JointDescription j;
    j.name = String(Required(node, path, "name"), path + ".name");
    j.parent = String(Required(node, path, "parent"), path + ".parent");
    const YAML::Node type = Required(node, path, "type");
    const std::string type_name = String(type, path + ".type");
    if (type_name == "revolute") {
      j.type = JointType::kRevolute;
    } else if (type_name == "prismatic") {
      j.type = JointType::kPrismatic;
    } else {
      Fail(type, path + ".type", "'" + type_name + "' is neither revolute nor prismatic");
    }
    j.axis = Vector(Required(node, path, "axis"), path + ".axis");
    if (const YAML::Node origin = node["origin"]) {
      ExpectMap(origin, path + ".origin", {"xyz", "rpy"});
      if (const YAML::Node xyz = origin["xyz"]) j.origin_xyz = Vector(xyz, path + ".origin.xyz");
      if (const YAML::Node rpy = origin["rpy"]) j.origin_rpy = Vector(rpy, path + ".origin.rpy");
    }
    const YAML::Node limits = Required(node, path, "limits");
    ExpectMap(limits, path + ".limits", {"lower", "upper", "velocity"});
    j.lower = Number(Required(limits, path + ".limits", "lower"), path + ".limits.lower");
    j.upper = Number(Required(limits, path + ".limits", "upper"), path + ".limits.upper");
    j.velocity = Number(Required(limits, path + ".limits", "velocity"), path + ".limits.velocity");
    if (const YAML::Node rest = node["rest"]) j.rest = Number(rest, path + ".rest");
    if (const YAML::Node centre = node["centre"]) j.centre = Number(centre, path + ".centre");
    if (const YAML::Node group = node["group"]) j.group = String(group, path + ".group");
    // The role: given, or said by the native file's groups (heel, torso, head; the rest are limbs).
    j.role = j.group == "heel" ? JointRole::kBase : j.group == "torso" ? JointRole::kBody
             : j.group == "head" ? JointRole::kGaze : JointRole::kLimb;
    if (const YAML::Node role = node["role"]) {
      const std::string name = String(role, path + ".role");
      if (name == "base") {
        j.role = JointRole::kBase;
      } else if (name == "body") {
        j.role = JointRole::kBody;
      } else if (name == "gaze") {
        j.role = JointRole::kGaze;
      } else if (name == "limb") {
        j.role = JointRole::kLimb;
      } else {
        Fail(role, path + ".role", "'" + name + "' is not base, body, gaze or limb");
      }
    }
    if (const YAML::Node avoidance = node["avoidance"]) j.avoidance = Bool(avoidance, path + ".avoidance");
    return j;
  }

  SegmentDescription ReadSegment(const YAML::Node& node, const std::string& path) {
    ExpectMap(node, path, {"name", "parent", "primitives"});
    SegmentDescription s;
    s.name = String(Required(node, path, "name"), path + ".name");
    s.parent = String(Required(node, path, "parent"), path + ".parent");
    const YAML::Node primitives = Sequence(Required(node, path, "primitives"), path + ".primitives");
    for (size_t k = 0; k < primitives.size(); ++k) {
      const YAML::Node p = primitives[k];
      const std::string ppath = Index(path + ".primitives", k);
      if (!p.IsMap()) Fail(p, ppath, "expected a map, got " + Text(p));
      const YAML::Node type = Required(p, ppath, "type");
      const std::string type_name = String(type, ppath + ".type");
      Primitive primitive;
      if (type_name == "sphere") {
        ExpectMap(p, ppath, {"type", "center", "radius"});
        primitive.kind = Primitive::Kind::kSphere;
        primitive.a = primitive.b = Vector(Required(p, ppath, "center"), ppath + ".center");
      } else if (type_name == "capsule") {
        ExpectMap(p, ppath, {"type", "a", "b", "radius"});
        primitive.kind = Primitive::Kind::kCapsule;
        primitive.a = Vector(Required(p, ppath, "a"), ppath + ".a");
        primitive.b = Vector(Required(p, ppath, "b"), ppath + ".b");
      } else {
        Fail(type, ppath + ".type", "'" + type_name + "' is neither sphere nor capsule");
      }
      primitive.radius = Number(Required(p, ppath, "radius"), ppath + ".radius");
      s.primitives.push_back(primitive);
    }
    return s;
  }

  control::EndEffectorDescription ReadEndEffector(const YAML::Node& node, const std::string& path) {
    ExpectMap(node, path, {"name", "tip", "limb"});
    control::EndEffectorDescription e;
    e.name = String(Required(node, path, "name"), path + ".name");
    e.tip = String(Required(node, path, "tip"), path + ".tip");
    if (const YAML::Node limb = node["limb"]) {
      Sequence(limb, path + ".limb");
      for (size_t k = 0; k < limb.size(); ++k) e.limb.push_back(String(limb[k], Index(path + ".limb", k)));
    }
    return e;
  }

  PointDescription ReadPoint(const YAML::Node& node, const std::string& path) {
    ExpectMap(node, path, {"name", "parent", "xyz"});
    PointDescription p;
    p.name = String(Required(node, path, "name"), path + ".name");
    p.parent = String(Required(node, path, "parent"), path + ".parent");
    p.p_LP = Vector(Required(node, path, "xyz"), path + ".xyz");
    return p;
  }

  void ReadPairs(const YAML::Node& node, RobotDescription& d) {
    ExpectMap(node, "collision_pairs", {"mode", "pairs"});
    if (const YAML::Node mode = node["mode"]) {
      const std::string name = String(mode, "collision_pairs.mode");
      if (name == "paper") {
        d.pair_selection = PairSelection::kListed;
      } else if (name == "all_non_adjacent") {
        d.pair_selection = PairSelection::kAllNonAdjacent;
      } else {
        Fail(mode, "collision_pairs.mode", "'" + name + "' is neither paper nor all_non_adjacent");
      }
    }
    if (const YAML::Node pairs = node["pairs"]) {
      Sequence(pairs, "collision_pairs.pairs");
      for (size_t i = 0; i < pairs.size(); ++i) {
        const std::string path = Index("collision_pairs.pairs", i);
        if (!pairs[i].IsSequence() || pairs[i].size() != 2) {
          Fail(pairs[i], path, "expected [segment, segment], got " + Text(pairs[i]));
        }
        Remember(pairs[i], path);
        d.pairs.emplace_back(String(pairs[i][0], Index(path, 0)), String(pairs[i][1], Index(path, 1)));
      }
    }
  }

  std::string source_;
  std::map<std::string, int> lines_;
};

YAML::Node ParseYaml(std::string_view yaml_text, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw RobotModelFileError(std::string(source) + ":" + std::to_string(e.mark.line + 1) + ":" +
                              std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  try {
    calibration::RejectYamlMergeKeys(root, std::string(source));
  } catch (const std::runtime_error& e) {
    throw RobotModelFileError(e.what());
  }
  return root;
}

std::string ReadFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw RobotModelFileError(file.string() + ": cannot open the robot model file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

control::RobotDescription ParseRobotDescription(std::string_view yaml_text, std::string_view source) {
  return RobotYamlReader(source).Read(ParseYaml(yaml_text, source));
}

control::RobotModel ParseRobotModel(std::string_view yaml_text, std::string_view source) {
  RobotYamlReader reader(source);
  const RobotDescription description = reader.Read(ParseYaml(yaml_text, source));
  try {
    return control::RobotModel(description);
  } catch (const control::ModelError& e) {
    throw RobotModelFileError(reader.Locate(e.what()));
  }
}

namespace {
// A file that cannot be read or parsed is left to the native reader, whose messages name it.
bool IsRobotFile(const std::filesystem::path& file) {
  try {
    return robot_model::IsRobotFile(file);
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace

control::RobotDescription LoadRobotDescription(const std::filesystem::path& file) {
  if (IsRobotFile(file)) {
    try {
      return robot_model::ImportRobot(file).description;
    } catch (const std::runtime_error& e) {
      throw RobotModelFileError(e.what());
    }
  }
  return ParseRobotDescription(ReadFile(file), file.string());
}

control::RobotModel LoadRobotModel(const std::filesystem::path& file) {
  if (IsRobotFile(file)) {
    const control::RobotDescription description = LoadRobotDescription(file);
    try {
      return control::RobotModel(description);
    } catch (const control::ModelError& e) {
      throw RobotModelFileError(file.string() + ": " + e.what());
    }
  }
  return ParseRobotModel(ReadFile(file), file.string());
}

std::filesystem::path DefaultRobotModelPath() {
  const std::filesystem::path relative = std::filesystem::path("robot_sim") / "models" / "humanoid.yaml";
  std::vector<std::filesystem::path> roots;
  if (const char* source_dir = std::getenv("POINTGUARD_SOURCE_DIR"); source_dir != nullptr && *source_dir != '\0') {
    roots.emplace_back(source_dir);
  }
  std::error_code error;
  for (std::filesystem::path dir = std::filesystem::current_path(error); !error && !dir.empty();
       dir = dir.parent_path()) {
    roots.push_back(dir);
    if (dir == dir.parent_path()) break;
  }
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  for (std::filesystem::path dir = exe.parent_path(); !error && !dir.empty(); dir = dir.parent_path()) {
    roots.push_back(dir);
    if (dir == dir.parent_path()) break;
  }
  std::string searched;
  for (const std::filesystem::path& root : roots) {
    const std::filesystem::path candidate = root / relative;
    if (std::filesystem::is_regular_file(candidate, error)) return candidate;
    searched += (searched.empty() ? "" : ", ") + root.string();
  }
  throw RobotModelFileError(relative.string() + ": not found under POINTGUARD_SOURCE_DIR, the working directory "
                            "or the executable's directories (" + searched + ")");
}

}  // namespace pointguard::robot_sim
