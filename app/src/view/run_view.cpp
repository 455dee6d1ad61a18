#include "pointguard/app/view/run_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::app::view {

// The page template and the bundled script (app/view/view.cmake compiles them in).
extern const char* const kViewPageHtml;
extern const char* const kViewBundleJs;

namespace {

namespace fs = std::filesystem;
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr std::uint8_t kHidden = 3;  // zone value of a disabled segment
constexpr double kPrimQuantumM = 1e-4;  // [m] of an int16 position

// Typed arrays appended to one little-endian blob, each aligned to its element size.
class Blob {
 public:
  template <typename T>
  void Add(const std::string& name, const char* type, const std::vector<T>& values) {
    while (bytes_.size() % 4 != 0) bytes_.push_back(0);
    const std::size_t offset = bytes_.size();
    bytes_.resize(offset + values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(bytes_.data() + offset, values.data(), values.size() * sizeof(T));
    arrays_[name] = {{"type", type}, {"offset", offset}, {"length", values.size()}};
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }
  const nlohmann::json& arrays() const { return arrays_; }

 private:
  std::vector<unsigned char> bytes_;
  nlohmann::json arrays_ = nlohmann::json::object();
};

void WriteBase64(std::ostream& out, const std::vector<unsigned char>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string line;
  line.reserve(4 * ((bytes.size() + 2) / 3));
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    line += kAlphabet[(v >> 18) & 63];
    line += kAlphabet[(v >> 12) & 63];
    line += kAlphabet[(v >> 6) & 63];
    line += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const unsigned v = (bytes[i] << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0);
    line += kAlphabet[(v >> 18) & 63];
    line += kAlphabet[(v >> 12) & 63];
    line += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    line += '=';
  }
  out << line;
}

std::string HtmlEscaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// JSON inside <script>: "</" would end the element.
std::string ScriptSafe(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) text.replace(at, 2, "<\\/");
  return text;
}

std::optional<double> Number(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return std::nullopt;
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

// A column of doubles, or nullopt when the log does not have it.
std::optional<std::vector<double>> Optional(const LogTable& log, const std::string& name) {
  if (!log.HasColumn(name)) return std::nullopt;
  return log.Doubles(name);
}

std::array<std::optional<std::vector<double>>, 3> Xyz(const LogTable& log, const std::string& prefix) {
  return {Optional(log, prefix + "_x"), Optional(log, prefix + "_y"), Optional(log, prefix + "_z")};
}

std::optional<Eigen::Vector3d> At(const std::array<std::optional<std::vector<double>>, 3>& xyz, std::size_t row) {
  if (!xyz[0] || !xyz[1] || !xyz[2]) return std::nullopt;
  const Eigen::Vector3d p((*xyz[0])[row], (*xyz[1])[row], (*xyz[2])[row]);
  if (!p.allFinite()) return std::nullopt;
  return p;
}

// targets.csv (tracked targets in B at the perception frames), per hand, in time order.
struct TrackedRow {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();
};

std::array<std::vector<TrackedRow>, 2> ReadTracked(const fs::path& path, const nlohmann::json& summary) {
  std::array<std::vector<TrackedRow>, 2> rows;
  if (!fs::exists(path)) return rows;
  std::map<std::int64_t, std::size_t> hand_of_id;
  const nlohmann::json* targets = nullptr;
  if (summary.contains("perception") && summary["perception"].contains("targets")) targets = &summary["perception"]["targets"];
  if (targets == nullptr || !targets->is_array()) return rows;
  for (const nlohmann::json& t : *targets) {
    if (t.contains("id") && t["id"].is_number_integer() && t.contains("hand") && t["hand"].is_string()) {
      hand_of_id[t["id"].get<std::int64_t>()] = t["hand"].get<std::string>() == "left" ? 1 : 0;
    }
  }
  const LogTable table = ReadCsvLog(path.string());
  if (table.columns().size() < 5) return rows;
  const std::vector<std::string>& c = table.columns();
  const std::vector<std::int64_t> t = table.Int64s(c[0]);
  const std::vector<std::int64_t> id = table.Int64s(c[1]);
  const std::vector<double> x = table.Doubles(c[2]), y = table.Doubles(c[3]), z = table.Doubles(c[4]);
  for (std::size_t i = 0; i < table.rows(); ++i) {
    const auto hand = hand_of_id.find(id[i]);
    if (hand == hand_of_id.end()) continue;
    rows[hand->second].push_back({t[i], {x[i], y[i], z[i]}});
  }
  for (auto& r : rows) std::stable_sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  return rows;
}

void Push3(std::vector<float>* out, const std::optional<Eigen::Vector3d>& p) {
  for (int k = 0; k < 3; ++k) out->push_back(p ? static_cast<float>((*p)[k]) : kNanF);
}

}  // namespace

std::string_view ViewPageTemplate() { return kViewPageHtml; }
std::string_view ViewScript() { return kViewBundleJs; }

ViewReport WriteRunView(const ViewOptions& options) {
  const fs::path log_path = options.run_dir / "log.csv";
  if (!fs::is_regular_file(log_path)) {
    throw std::runtime_error("view: " + log_path.string() + ": does not exist (RUN_DIR must hold a run's log.csv)");
  }
  const fs::path summary_path = options.run_dir / "summary.json";
  const nlohmann::json summary = fs::exists(summary_path) ? ReadJsonFile(summary_path.string()) : nlohmann::json::object();
  const nlohmann::json run = summary.contains("run") ? summary["run"] : nlohmann::json::object();
  const nlohmann::json params = summary.contains("params") ? summary["params"] : nlohmann::json::object();

  fs::path model_path = options.model;
  if (model_path.empty() && run.contains("model") && run["model"].is_string()) model_path = run["model"].get<std::string>();
  if (model_path.empty()) model_path = robot_sim::DefaultRobotModelPath();
  const control::RobotModel model = robot_sim::LoadRobotModel(model_path);

  control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  for (auto [key, field] : {std::pair{"d_a", &config.d_a}, std::pair{"d_b", &config.d_b},
                            std::pair{"gaze_margin", &config.gaze_margin}, std::pair{"gaze_radius", &config.gaze_radius}}) {
    if (const auto v = Number(params, key)) *field = *v;
  }
  control::Controller controller(model, config);
  control::CollisionWorld& world = controller.world();
  std::optional<Eigen::Vector3d> gaze_origin_B;
  if (run.contains("gaze_origin_B") && run["gaze_origin_B"].is_array() && run["gaze_origin_B"].size() == 3) {
    gaze_origin_B = Eigen::Vector3d(run["gaze_origin_B"][0].get<double>(), run["gaze_origin_B"][1].get<double>(),
                                    run["gaze_origin_B"][2].get<double>());
  }
  const int camera_point = model.FindPoint(config.camera);

  const LogTable log = ReadCsvLog(log_path.string());
  const std::size_t n = log.rows();
  if (n == 0) throw std::runtime_error("view: " + log_path.string() + ": has no rows");
  std::vector<std::vector<double>> q_columns;
  for (const control::Joint& joint : model.joints()) {
    const std::string column = "q_" + joint.name;
    if (!log.HasColumn(column)) {
      throw std::runtime_error("view: " + log_path.string() + ": no column '" + column + "' for joint '" + joint.name +
                               "' of model '" + model.name() + "' (" + model_path.string() +
                               "); --model names the model the run used");
    }
    q_columns.push_back(log.Doubles(column));
  }
  const std::vector<std::int64_t> t_ns = log.Int64s("t_ns");
  const auto d_log = Optional(log, "d_m");
  const auto f_log = Optional(log, "f_d");
  const auto F_log = Optional(log, "force_mps");
  const std::array<std::optional<std::vector<double>>, 2> gaze_on = {Optional(log, "gaze_right_on"), Optional(log, "gaze_left_on")};
  const std::array goal = {Xyz(log, "target_right"), Xyz(log, "target_left")};
  const std::array truth = {Xyz(log, "true_right"), Xyz(log, "true_left")};
  const auto tracked_rows = ReadTracked(options.run_dir / "targets.csv", summary);

  // Segments and primitives: the world's (robot, then gaze capsules and held objects).
  const int num_segments = world.num_segments();
  nlohmann::json segments = nlohmann::json::array();
  nlohmann::json primitives = nlohmann::json::array();
  std::size_t stride = 0;
  for (int s = 0; s < num_segments; ++s) {
    segments.push_back({{"name", world.segment_name(s)}, {"robot", s < static_cast<int>(model.segments().size())}});
    for (const control::Primitive& p : world.WorldPrimitives(s)) {
      const bool capsule = p.kind == control::Primitive::Kind::kCapsule;
      primitives.push_back({{"segment", s}, {"capsule", capsule}, {"radius", p.radius}, {"offset", stride}});
      stride += capsule ? 6 : 3;
    }
  }
  std::array<int, 2> gaze_segment = {controller.gaze_segment(control::Hand::kRight), controller.gaze_segment(control::Hand::kLeft)};

  control::KinematicsWorkspace ws(model);
  control::CollisionReport report(256);
  Eigen::VectorXd q(model.num_joints());
  std::vector<float> time, d, f, F, prims, closest, goal_out, truth_out, tracked_out;
  std::vector<std::uint8_t> zones;
  std::vector<std::int16_t> closest_pair;
  std::map<std::pair<int, int>, int> pair_index;
  nlohmann::json pairs = nlohmann::json::array();
  std::vector<double> segment_d(static_cast<std::size_t>(num_segments));
  std::array<std::size_t, 2> tracked_next{};
  ViewReport result;
  for (std::size_t row = 0; row < n; ++row) {
    for (int j = 0; j < model.num_joints(); ++j) q[j] = q_columns[static_cast<std::size_t>(j)][row];
    if (!q.allFinite()) throw std::runtime_error("view: " + log_path.string() + ": row " + std::to_string(row + 2) + " has a non-finite joint value");
    control::ForwardKinematics(model, q, ws);
    // The gaze capsules as the controller builds them: from the camera to each goal, gaze_margin short.
    const Eigen::Vector3d p_WC = gaze_origin_B ? Eigen::Vector3d(ws.X_WB() * *gaze_origin_B)
                                 : camera_point >= 0 ? ws.PointInWorld(model.points()[static_cast<std::size_t>(camera_point)])
                                                     : Eigen::Vector3d::Zero();
    for (std::size_t h = 0; h < 2; ++h) {
      const int s = gaze_segment[h];
      if (s < 0) continue;
      bool on = gaze_on[h] && (*gaze_on[h])[row] == 1.0;
      const std::optional<Eigen::Vector3d> g = At(goal[h], row);
      if (on && g) {
        const Eigen::Vector3d line = *g - p_WC;
        const double length = line.norm();
        if (length > config.gaze_margin + 1e-3) {
          world.SetPrimitive(s, 0, control::Primitive::MakeCapsule({p_WC, *g - line * (config.gaze_margin / length), config.gaze_radius}));
        } else {
          on = false;
        }
      } else {
        on = false;
      }
      world.SetEnabled(s, on);
    }
    world.UpdatePoses(ws);
    world.Evaluate(config.d_a, report);

    time.push_back(static_cast<float>(1e-9 * static_cast<double>(t_ns[row] - t_ns[0])));
    d.push_back(d_log ? static_cast<float>((*d_log)[row]) : static_cast<float>(report.num_evaluated > 0 ? report.closest.distance : kNanF));
    f.push_back(f_log ? static_cast<float>((*f_log)[row]) : kNanF);
    F.push_back(F_log ? static_cast<float>((*F_log)[row]) : kNanF);
    for (int s = 0; s < num_segments; ++s) {
      for (const control::Primitive& p : world.WorldPrimitives(s)) {
        for (int k = 0; k < 3; ++k) prims.push_back(static_cast<float>(p.a[k]));
        if (p.kind == control::Primitive::Kind::kCapsule) {
          for (int k = 0; k < 3; ++k) prims.push_back(static_cast<float>(p.b[k]));
        }
      }
    }
    // A segment's zone is its closest pair's (the nearest pair it is in, if below d_a).
    std::fill(segment_d.begin(), segment_d.end(), std::numeric_limits<double>::infinity());
    for (const control::SegmentDistance& pair : report.near()) {
      for (const int s : {pair.segment_a, pair.segment_b}) {
        if (s >= 0 && s < num_segments) segment_d[static_cast<std::size_t>(s)] = std::min(segment_d[static_cast<std::size_t>(s)], pair.distance);
      }
    }
    for (int s = 0; s < num_segments; ++s) {
      const double ds = segment_d[static_cast<std::size_t>(s)];
      zones.push_back(!world.enabled(s) ? kHidden : ds <= config.d_b ? 2 : ds <= config.d_a ? 1 : 0);
    }
    if (report.num_evaluated > 0) {
      const control::SegmentDistance& c = report.closest;
      for (int k = 0; k < 3; ++k) closest.push_back(static_cast<float>(c.p_WA[k]));
      for (int k = 0; k < 3; ++k) closest.push_back(static_cast<float>(c.p_WB[k]));
      closest.push_back(static_cast<float>(c.distance));
      const auto key = std::make_pair(c.segment_a, c.segment_b);
      auto it = pair_index.find(key);
      if (it == pair_index.end()) {
        it = pair_index.emplace(key, static_cast<int>(pairs.size())).first;
        pairs.push_back({world.segment_name(c.segment_a), world.segment_name(c.segment_b)});
      }
      closest_pair.push_back(static_cast<std::int16_t>(std::min(it->second, 32767)));
      if (d_log && std::isfinite((*d_log)[row])) {
        ++result.closest_checked;
        if (std::abs(c.distance - (*d_log)[row]) > 1e-6) ++result.closest_mismatches;
      }
    } else {
      closest.insert(closest.end(), 7, kNanF);
      closest_pair.push_back(-1);
    }
    for (std::size_t h = 0; h < 2; ++h) {
      Push3(&goal_out, At(goal[h], row));
      Push3(&truth_out, At(truth[h], row));
      const auto& rows = tracked_rows[h];
      while (tracked_next[h] < rows.size() && rows[tracked_next[h]].t_ns <= t_ns[row]) ++tracked_next[h];
      std::optional<Eigen::Vector3d> p_W;
      if (tracked_next[h] > 0) p_W = ws.X_WB() * rows[tracked_next[h] - 1].p_BT;
      Push3(&tracked_out, p_W);
    }
  }

  Blob blob;
  blob.Add("t", "f32", time);
  blob.Add("d", "f32", d);
  blob.Add("f", "f32", f);
  blob.Add("F", "f32", F);
  // Positions as int16 of 0.1 mm when every one is within 3.2 m of W's origin (half the page of
  // float32, which loads in half the time), else float32.
  const bool quantised = std::all_of(prims.begin(), prims.end(), [](float v) { return std::abs(v) < 3.2f; });
  if (quantised) {
    std::vector<std::int16_t> quanta(prims.size());
    for (std::size_t i = 0; i < prims.size(); ++i) quanta[i] = static_cast<std::int16_t>(std::lround(prims[i] / kPrimQuantumM));
    blob.Add("prims", "i16", quanta);
  } else {
    blob.Add("prims", "f32", prims);
  }
  blob.Add("closest", "f32", closest);
  blob.Add("goal", "f32", goal_out);
  blob.Add("truth", "f32", truth_out);
  blob.Add("tracked", "f32", tracked_out);
  blob.Add("closest_pair", "i16", closest_pair);
  blob.Add("zones", "u8", zones);

  const std::string name = fs::weakly_canonical(options.run_dir).filename().string();
  const std::string kind = run.contains("kind") && run["kind"].is_string() ? run["kind"].get<std::string>()
                           : summary.contains("scenario")                  ? "scenario " + summary["scenario"].get<std::string>()
                                                                            : "run";
  nlohmann::json meta = {{"version", 1},
                         {"title", "pointguard view: " + name + " (" + kind + ", model " + model.name() + ")"},
                         {"model", model.name()},
                         {"ticks", n},
                         {"d_a", config.d_a},
                         {"d_b", config.d_b},
                         {"segments", segments},
                         {"primitives", primitives},
                         {"prim_stride", stride},
                         {"prim_scale", quantised ? kPrimQuantumM : 1.0},
                         {"pairs", pairs},
                         {"closest_checked", result.closest_checked},
                         {"closest_mismatches", result.closest_mismatches},
                         {"arrays", blob.arrays()}};

  result.path = options.out.empty() ? options.run_dir / "view.html" : options.out;
  result.ticks = static_cast<std::int64_t>(n);
  const fs::path temporary = result.path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("view: cannot write " + temporary.string());
    const std::string_view page = ViewPageTemplate();
    std::size_t at = 0;
    for (;;) {
      const std::size_t mark = page.find('@', at);
      if (mark == std::string_view::npos) break;
      const std::size_t end = page.find('@', mark + 1);
      if (end == std::string_view::npos) break;
      const std::string_view key = page.substr(mark + 1, end - mark - 1);
      out << page.substr(at, mark - at);
      if (key == "TITLE") out << HtmlEscaped(meta["title"].get<std::string>());
      else if (key == "META") out << ScriptSafe(meta.dump());
      else if (key == "DATA") WriteBase64(out, blob.bytes());
      else if (key == "SCRIPT") out << ViewScript();
      else out << page.substr(mark, end - mark + 1);
      at = end + 1;
    }
    out << page.substr(at);
    out.flush();
    if (!out) throw std::runtime_error("view: writing " + temporary.string() + " failed");
  }
  fs::rename(temporary, result.path);
  result.bytes = fs::file_size(result.path);
  return result;
}

}  // namespace pointguard::app::view
