#include "pointguard/app/pipeline/run_config.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pointguard/calibration/yaml_merge_keys.h"

namespace pointguard::app {
namespace {

// A mapping key as text; a key that is itself a sequence or mapping names its line.
std::string KeyText(const YAML::Node& key, const std::string& source, const std::string& path) {
  if (!key.IsScalar()) {
    throw std::runtime_error(source + ":" + std::to_string(key.Mark().line + 1) + ": " +
                             (path.empty() ? std::string() : path + ": ") + "a key that is not a plain name");
  }
  return key.Scalar();
}

// One mapping of the file, with its path for messages ("perception.").
class Section {
 public:
  Section(const YAML::Node& node, std::string source, std::string path)
      : node_(node), source_(std::move(source)), path_(std::move(path)) {
    if (!node_.IsMap()) Fail("", node_.IsScalar() ? "'" + node_.Scalar() + "' is not a mapping" : "is not a mapping");
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    const std::string field = key.empty() ? path_ : path_ + "." + key;
    throw std::runtime_error(source_ + ": " + field + ": " + what);
  }
  std::string Text(const YAML::Node& value, const std::string& key) const {
    if (!value.IsScalar()) Fail(key, "is not a scalar");
    return value.Scalar();
  }
  double Number(const YAML::Node& value, const std::string& key) const {
    const std::string text = Text(value, key);
    double out = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
    if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(out)) {
      Fail(key, "'" + text + "' is not a number");
    }
    return out;
  }
  bool Bool(const YAML::Node& value, const std::string& key) const {
    const std::string text = Text(value, key);
    if (text == "true" || text == "on" || text == "yes") return true;
    if (text == "false" || text == "off" || text == "no") return false;
    Fail(key, "'" + text + "' is not true or false");
  }
  int Int(const YAML::Node& value, const std::string& key) const {
    const double x = Number(value, key);
    if (x != static_cast<double>(static_cast<long long>(x)) || x < -1e9 || x > 1e9) {
      Fail(key, "'" + Text(value, key) + "' is not an integer");
    }
    return static_cast<int>(x);
  }
  // Calls visit(key, value) for each entry; visit returns false for an unknown key. YAML
  // parsers keep the last of two equal keys, so a repeated one is an error, not a silent override.
  template <class Visit>
  void ForEach(Visit&& visit) const {
    std::vector<std::string> seen;
    for (const auto& entry : node_) {
      const std::string key = KeyText(entry.first, source_, path_);
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) Fail(key, "given twice");
      seen.push_back(key);
      if (!visit(key, entry.second)) Fail(key, "unknown field");
    }
  }
  // Runs `validate`, turning its std::invalid_argument into this file's error (at `key`, when
  // the check is about one field).
  template <class Validate>
  void Check(Validate&& validate, const std::string& key = "") const {
    try {
      validate();
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(source_ + ": " + (key.empty() ? path_ : path_ + "." + key) + ": " + e.what());
    }
  }

 private:
  YAML::Node node_;
  std::string source_;
  std::string path_;
};

void ApplyController(const Section& s, control::ControllerConfig& c) {
  s.ForEach([&](const std::string& key, const YAML::Node& value) {
    if (key == "mode") {
      const std::string text = s.Text(value, key);
      if (!control::ParseAvoidanceMode(text, c.mode)) s.Fail(key, "'" + text + "' is not 'paper', 'multi-pair' or 'qp'");
      return true;
    }
    if (key == "safety_filter") {
      c.safety_filter = s.Bool(value, key);
      return true;
    }
    return c.Set(key, s.Number(value, key));
  });
  s.Check([&] { c.Validate(); });
}

void ApplyPerception(const Section& s, RunConfig& config) {
  perception::TargetPerceptionSettings& p = config.perception;
  perception::TrackerSettings& t = p.tracking;
  perception::StereoTagDetectorSettings& d = p.detection;
  s.ForEach([&](const std::string& key, const YAML::Node& value) {
    const auto number = [&] { return s.Number(value, key); };
    if (key == "rate_hz") {
      config.perception_rate_hz = number();
      if (!(config.perception_rate_hz > 0 && config.perception_rate_hz <= 200)) s.Fail(key, s.Text(value, key) + " Hz is not in (0, 200]");
    } else if (key == "latency_ms") {
      config.perception_latency_s = number() / 1000.0;
      if (config.perception_latency_s < 0 || config.perception_latency_s > 1) s.Fail(key, s.Text(value, key) + " ms is not in [0, 1000]");
    } else if (key == "lost_policy") {
      const std::string text = s.Text(value, key);
      s.Check([&] { config.lost_policy = ParseLostTargetPolicy(text); }, key);
    } else if (key == "roi_tracking") {
      p.roi_tracking = s.Bool(value, key);
    } else if (key == "full_frame_every") {
      p.full_frame_every = s.Int(value, key);
    } else if (key == "roi_margin_px") {
      p.roi_margin_px = number();
    } else if (key == "min_decision_margin") {
      d.min_decision_margin = number();
    } else if (key == "max_epipolar_error_px") {
      d.max_epipolar_error_px = number();
    } else if (key == "max_fit_rms_px") {
      d.max_fit_rms_px = number();
    } else if (key == "quad_decimate") {
      d.detector.quad_decimate = static_cast<float>(number());
    } else if (key == "acceleration_noise") {
      t.acceleration_noise = number();
    } else if (key == "coast_after_s") {
      t.coast_after_s = number();
    } else if (key == "lost_after_s") {
      t.lost_after_s = number();
    } else if (key == "max_extrapolation_s") {
      t.max_extrapolation_s = number();
    } else if (key == "gate_chi2") {
      t.gate_chi2 = number();
    } else {
      return false;
    }
    return true;
  });
  s.Check([&] { perception::ValidateTargetPerceptionSettings(p); });
}

void ApplyDds(const Section& s, DdsSettings& dds) {
  s.ForEach([&](const std::string& key, const YAML::Node& value) {
    if (key == "enabled") {
      dds.enabled = s.Bool(value, key);
    } else if (key == "domain_id") {
      const int id = s.Int(value, key);
      if (id < 0 || id > 232) s.Fail(key, s.Text(value, key) + " is not in [0, 232]");
      dds.domain_id = static_cast<std::uint32_t>(id);
    } else if (key == "config") {
      dds.config = s.Text(value, key);
    } else {
      return false;
    }
    return true;
  });
}

void ApplySim(const Section& s, SimSettings& sim) {
  s.ForEach([&](const std::string& key, const YAML::Node& value) {
    if (key == "duration_s") {
      sim.duration_s = s.Number(value, key);
      if (!(sim.duration_s > 0 && sim.duration_s <= 3600)) s.Fail(key, s.Text(value, key) + " s is not in (0, 3600]");
    } else if (key == "seed") {
      const double seed = s.Number(value, key);
      if (seed < 0 || seed != static_cast<double>(static_cast<std::uint64_t>(seed))) s.Fail(key, "'" + s.Text(value, key) + "' is not a non-negative integer");
      sim.seed = static_cast<std::uint64_t>(seed);
    } else if (key == "noise_sigma") {
      sim.noise_sigma = s.Number(value, key);
      if (sim.noise_sigma < 0) s.Fail(key, s.Text(value, key) + " is negative");
    } else if (key == "walk") {
      sim.walk = s.Bool(value, key);
    } else if (key == "occlusion_avoidance") {
      sim.occlusion_avoidance = s.Bool(value, key);
    } else {
      return false;
    }
    return true;
  });
}

}  // namespace

void ApplyRunConfigText(const std::string& yaml_text, const std::string& source, RunConfig& config) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  calibration::RejectYamlMergeKeys(root, source);
  if (root.IsNull()) return;  // an empty file overrides nothing
  if (!root.IsMap()) throw std::runtime_error(source + ": the top level is not a mapping of sections");
  std::vector<std::string> seen;
  for (const auto& entry : root) {
    const std::string section = KeyText(entry.first, source, "");
    if (std::find(seen.begin(), seen.end(), section) != seen.end()) {
      throw std::runtime_error(source + ": " + section + ": section given twice");
    }
    seen.push_back(section);
    const Section s(entry.second, source, section);
    if (section == "controller") {
      ApplyController(s, config.controller);
    } else if (section == "perception") {
      ApplyPerception(s, config);
    } else if (section == "dds") {
      ApplyDds(s, config.dds);
    } else if (section == "sim") {
      ApplySim(s, config.sim);
    } else {
      throw std::runtime_error(source + ": " + section + ": unknown section (known: controller, perception, dds, sim)");
    }
  }
}

std::string ReadRunConfigText(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw std::runtime_error(path.string() + ": the config file does not exist");
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::runtime_error(path.string() + ": is not a file (a config is one YAML file)");
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read the config file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void ApplyRunConfigFile(const std::filesystem::path& path, RunConfig& config) {
  ApplyRunConfigText(ReadRunConfigText(path), path.string(), config);
}

}  // namespace pointguard::app
