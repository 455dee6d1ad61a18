#include "pointguard/robot_sim/scenario_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>

#include "pointguard/calibration/yaml_merge_keys.h"
#include "pointguard/control/controller.h"

namespace pointguard::robot_sim {
namespace {

using Eigen::Vector3d;

class ScenarioReader {
 public:
  ScenarioReader(std::string_view source, const control::RobotModel& model) : source_(source), model_(model) {}

  ScenarioSpec Read(const YAML::Node& root) {
    ScenarioSpec s;
    ExpectMap(root, "", {"name", "description", "duration", "initial", "events", "walk", "gaze_capsules", "object",
                         "gains"});
    s.name = root["name"] ? Text(root["name"], "name") : std::filesystem::path(source_).stem().string();
    if (s.name.empty()) Fail(root["name"], "name", "must not be empty");
    s.description = root["description"] ? Text(root["description"], "description") : "scenario file " + source_;
    s.duration = Number(Required(root, "", "duration"), "duration");
    // An hour of 5 ms ticks is 720,000 log rows; longer is a typo, not an experiment.
    if (!(s.duration > 0.0 && s.duration <= 3600.0)) {
      Fail(root["duration"], "duration", Value(root["duration"]) + " s is not in (0, 3600]");
    }
    if (const YAML::Node initial = root["initial"]) {
      ExpectMap(initial, "initial", {});
      for (const auto& entry : initial) {
        const std::string joint = entry.first.Scalar();
        const std::string path = "initial." + joint;
        const int j = model_.FindJoint(joint);
        if (j < 0) Fail(entry.first, path, "'" + joint + "' is not a joint of model '" + model_.name() + "'");
        const double q = Number(entry.second, path);
        const control::Joint& limits = model_.joint(j);
        if (q < limits.lower || q > limits.upper) {
          Fail(entry.second, path, Value(entry.second) + " is outside the joint's limits [" + Num(limits.lower) + ", " +
                                       Num(limits.upper) + "]");
        }
        s.initial[joint] = q;
      }
    }
    const YAML::Node events = Required(root, "", "events");
    if (!events.IsNull()) {
      if (!events.IsSequence()) Fail(events, "events", "expected a sequence, got " + Kind(events));
      for (size_t i = 0; i < events.size(); ++i) {
        const std::string path = "events[" + std::to_string(i) + "]";
        s.events.push_back(ReadEvent(events[i], path));
        // An event the run never reaches is a typo in t or in duration, not a no-op.
        if (s.events.back().t > s.duration) {
          Fail(events[i]["t"], path + ".t", Value(events[i]["t"]) + " s is after the scenario's end (duration " +
                                                Value(root["duration"]) + " s)");
        }
      }
    }
    if (const YAML::Node walk = root["walk"]) s.walk = ReadWalk(walk);
    if (const YAML::Node gaze = root["gaze_capsules"]) s.gaze_capsules = Bool(gaze, "gaze_capsules");
    if (const YAML::Node object = root["object"]) s.object = ReadObject(object);
    if (const YAML::Node gains = root["gains"]) {
      ExpectMap(gains, "gains", {});
      control::ControllerConfig probe;
      for (const auto& entry : gains) {
        const std::string name = entry.first.Scalar();
        const double value = Number(entry.second, "gains." + name);
        if (!probe.Set(name, value)) Fail(entry.first, "gains." + name, "'" + name + "' is not a controller gain");
        s.gains[name] = value;
      }
    }
    return s;
  }

 private:
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& path, const std::string& what) const {
    std::string where = source_;
    if (node.IsDefined() && node.Mark().line >= 0) where += ":" + std::to_string(node.Mark().line + 1);
    throw ScenarioFileError(where + ": " + path + ": " + what);
  }

  static std::string Num(double x) {
    std::ostringstream out;
    out << x;
    return out.str();
  }
  static std::string Kind(const YAML::Node& node) {
    if (node.IsScalar()) return calibration::QuoteYamlScalar(node.Scalar());
    if (node.IsSequence()) return "a sequence";
    if (node.IsMap()) return "a map";
    return "nothing";
  }
  static std::string Value(const YAML::Node& node) { return node.IsScalar() ? node.Scalar() : Kind(node); }
  static std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

  // An empty key list allows any key (a name -> value map).
  void ExpectMap(const YAML::Node& node, const std::string& path, std::initializer_list<const char*> keys) const {
    if (!node.IsMap()) Fail(node, path.empty() ? "document" : path, "expected a map, got " + Kind(node));
    // YAML parsers keep the last of two equal keys: a repeated one is an error here.
    std::set<std::string> seen;
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) Fail(entry.first, path.empty() ? "document" : path, "a key that is not a plain name");
      if (!seen.insert(entry.first.Scalar()).second) Fail(entry.first, Join(path, entry.first.Scalar()), "given twice");
    }
    if (keys.size() == 0) return;
    const std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& entry : node) {
      if (!allowed.contains(entry.first.Scalar())) Fail(entry.first, Join(path, entry.first.Scalar()), "unknown field");
    }
  }

  YAML::Node Required(const YAML::Node& map, const std::string& path, const char* key) const {
    const YAML::Node node = map[key];
    if (!node) Fail(map, Join(path, key), "missing");
    return node;
  }

  std::string Text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) Fail(node, path, "expected a string, got " + Kind(node));
    return node.Scalar();
  }

  double Number(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) Fail(node, path, "expected a number, got " + Kind(node));
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value)) Fail(node, path, "'" + node.Scalar() + "' is not a number");
    if (!std::isfinite(value)) Fail(node, path, node.Scalar() + " is not finite");
    return value;
  }

  bool Bool(const YAML::Node& node, const std::string& path) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      Fail(node, path, Kind(node) + " is not true or false");
    }
    return value;
  }

  Vector3d Point(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence() || node.size() != 3) Fail(node, path, "expected [x, y, z], got " + Kind(node));
    Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = Number(node[static_cast<size_t>(k)], path + "[" + std::to_string(k) + "]");
    return p;
  }

  control::Hand HandOf(const YAML::Node& node, const std::string& path) const {
    const std::string hand = Text(node, path);
    if (hand == "right") return control::Hand::kRight;
    if (hand == "left") return control::Hand::kLeft;
    Fail(node, path, "'" + hand + "' is not 'right' or 'left'");
  }

  TargetEvent ReadEvent(const YAML::Node& node, const std::string& path) const {
    ExpectMap(node, path, {"t", "hand", "p_W", "gaze"});
    TargetEvent e;
    e.t = Number(Required(node, path, "t"), path + ".t");
    if (e.t < 0.0) Fail(node["t"], path + ".t", Value(node["t"]) + " is negative");
    if (node["gaze"]) {
      if (node["hand"] || node["p_W"]) Fail(node, path, "an event sets either a hand's p_W or the gaze point, not both");
      e.gaze = true;
      e.p_W = Point(node["gaze"], path + ".gaze");
      return e;
    }
    e.hand = HandOf(Required(node, path, "hand"), path + ".hand");
    e.p_W = Point(Required(node, path, "p_W"), path + ".p_W");
    return e;
  }

  WalkCommand ReadWalk(const YAML::Node& node) const {
    ExpectMap(node, "walk", {"distance", "step_length", "step_period", "step_height", "start_time"});
    WalkCommand w;
    auto field = [&](const char* key, double& value, bool positive) {
      const YAML::Node n = node[key];
      if (!n) return;
      value = Number(n, std::string("walk.") + key);
      if (positive ? !(value > 0.0) : value < 0.0) {
        Fail(n, std::string("walk.") + key, Value(n) + (positive ? " is not positive" : " is negative"));
      }
    };
    field("distance", w.distance, false);
    field("step_length", w.step_length, true);
    field("step_period", w.step_period, true);
    field("step_height", w.step_height, false);
    field("start_time", w.start_time, false);
    return w;
  }

  HeldObject ReadObject(const YAML::Node& node) const {
    ExpectMap(node, "object", {"hand", "a", "b", "radius"});
    HeldObject o;
    o.hand = HandOf(Required(node, "object", "hand"), "object.hand");
    o.capsule_L.a = Point(Required(node, "object", "a"), "object.a");
    o.capsule_L.b = Point(Required(node, "object", "b"), "object.b");
    o.capsule_L.radius = Number(Required(node, "object", "radius"), "object.radius");
    if (!(o.capsule_L.radius > 0.0)) Fail(node["radius"], "object.radius", Value(node["radius"]) + " is not positive");
    // Something a hand holds: thicker than the torso is a unit slip (cm for m), not an object.
    if (o.capsule_L.radius > 0.3) Fail(node["radius"], "object.radius", Value(node["radius"]) + " m is more than 0.3 m");
    return o;
  }

  std::string source_;
  const control::RobotModel& model_;
};

}  // namespace

ScenarioSpec ParseScenario(std::string_view yaml_text, std::string_view source, const control::RobotModel& model) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw ScenarioFileError(std::string(source) + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  try {
    calibration::RejectYamlMergeKeys(root, std::string(source));
  } catch (const std::runtime_error& e) {
    throw ScenarioFileError(e.what());
  }
  return ScenarioReader(source, model).Read(root);
}

ScenarioSpec LoadScenarioFile(const std::filesystem::path& file, const control::RobotModel& model) {
  if (!std::filesystem::is_regular_file(file)) {
    throw ScenarioFileError("scenario file '" + file.string() + "': does not exist (or is not a file)");
  }
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ScenarioFileError("scenario file '" + file.string() + "': cannot be read");
  return ParseScenario(text.str(), file.string(), model);
}

}  // namespace pointguard::robot_sim
