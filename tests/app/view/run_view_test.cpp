// `pointguard view`: view.html from a scenario run, its data checked against the model and the
// log, and bad inputs named.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pointguard/app/scenario_report.h"
#include "pointguard/app/view/run_view.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/scenario.h"
#include "support/robot_files.h"
#include "support/scratch_dir.h"

namespace pointguard::app::view {
namespace {

using ::pointguard::testing::Humanoid;

ViewOptions Options(const std::filesystem::path& run_dir) {
  ViewOptions options;
  options.run_dir = run_dir;
  return options;
}

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Between(const std::string& text, const std::string& open, const std::string& close) {
  const std::size_t a = text.find(open);
  const std::size_t b = text.find(close, a + open.size());
  EXPECT_NE(a, std::string::npos) << open;
  EXPECT_NE(b, std::string::npos) << close;
  return text.substr(a + open.size(), b - a - open.size());
}

std::vector<unsigned char> Base64(const std::string& text) {
  std::vector<unsigned char> out;
  unsigned value = 0;
  int bits = 0;
  for (const char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    else continue;
    value = (value << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((value >> bits) & 0xff));
    }
  }
  return out;
}

TEST(RunView, TheOcclusionScenarioPageHoldsWhatTheControllerSaw) {
  const pointguard::testing::ScratchDir dir;
  const control::RobotModel& model = Humanoid();
  const robot_sim::ScenarioSpec spec = robot_sim::MakeScenario("occlusion_avoidance", model);
  RunScenarioToDirectory(model, spec, control::ControllerConfig::FromModel(model), dir.path().string());
  const ViewReport report = WriteRunView(Options(dir.path()));
  EXPECT_EQ(report.path, dir / "view.html");
  ASSERT_GT(report.ticks, 100);
  EXPECT_EQ(report.closest_checked, report.ticks);
  EXPECT_EQ(report.closest_mismatches, 0) << "the recomputed closest pair (gaze capsules included) must be the logged one";

  const std::string html = Slurp(report.path);
  EXPECT_EQ(report.bytes, html.size());
  EXPECT_EQ(html.find("<script src"), std::string::npos) << "the page must load nothing";
  EXPECT_EQ(html.find("<link"), std::string::npos) << "the page must load nothing";
  const nlohmann::json meta = nlohmann::json::parse(Between(html, "id=\"pointguard-meta\">", "</script>"));
  const std::vector<unsigned char> data = Base64(Between(html, "id=\"pointguard-data\">", "</script>"));
  EXPECT_EQ(meta["ticks"].get<std::int64_t>(), report.ticks);
  EXPECT_EQ(meta["d_a"].get<double>(), model.parameters().d_a);

  // The robot's primitives at the last tick are the model's at the logged q.
  const auto prims = meta["arrays"]["prims"];
  const std::size_t stride = meta["prim_stride"].get<std::size_t>();
  ASSERT_EQ(prims["length"].get<std::size_t>(), stride * static_cast<std::size_t>(report.ticks));
  ASSERT_EQ(prims["type"], "i16") << "the humanoid stays within 3.2 m: positions in 0.1 mm";
  const double scale = meta["prim_scale"].get<double>();
  const auto* values = reinterpret_cast<const std::int16_t*>(data.data() + prims["offset"].get<std::size_t>());
  control::KinematicsWorkspace ws(model);
  // The scenario's final q: rebuilt from the log's last row.
  std::ifstream log(dir / "log.csv");
  std::string header, line, last;
  std::getline(log, header);
  while (std::getline(log, line)) last = line;
  std::vector<std::string> names, cells;
  for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  for (std::stringstream c(last); std::getline(c, line, ',');) cells.push_back(line);
  cells.resize(names.size());
  Eigen::VectorXd q(model.num_joints());
  for (int j = 0; j < model.num_joints(); ++j) {
    const auto it = std::find(names.begin(), names.end(), "q_" + model.joint(j).name);
    ASSERT_NE(it, names.end());
    q[j] = std::stod(cells[static_cast<std::size_t>(it - names.begin())]);
  }
  control::ForwardKinematics(model, q, ws);
  const std::size_t last_tick = static_cast<std::size_t>(report.ticks - 1);
  for (const nlohmann::json& p : meta["primitives"]) {
    const int s = p["segment"].get<int>();
    if (s >= static_cast<int>(model.segments().size())) continue;  // a virtual segment
    const control::Segment& segment = model.segments()[static_cast<std::size_t>(s)];
    const std::int16_t* v = values + last_tick * stride + p["offset"].get<std::size_t>();
    bool found = false;
    for (const control::Primitive& prim : segment.primitives) {
      const Eigen::Vector3d a = ws.X_WL(segment.link) * prim.a;
      found |= (scale * Eigen::Vector3d(v[0], v[1], v[2]) - a).norm() < 1e-4 && prim.radius == p["radius"].get<double>();
    }
    EXPECT_TRUE(found) << segment.name << ": no primitive of the model at the page's position "
                       << (scale * Eigen::Vector3d(v[0], v[1], v[2])).transpose() << " (first: "
                       << (ws.X_WL(segment.link) * segment.primitives[0].a).transpose() << ")";
  }
  // The gaze capsules are in the page as virtual segments, shown while on.
  int virtual_segments = 0;
  for (const nlohmann::json& s : meta["segments"]) virtual_segments += s["robot"].get<bool>() ? 0 : 1;
  EXPECT_GE(virtual_segments, 2);
}

TEST(RunView, AMissingJointColumnNamesTheFileTheColumnAndTheModel) {
  const pointguard::testing::ScratchDir dir;
  dir.Write("log.csv", "t_ns,tick,d_m\n0,0,0.1\n");
  try {
    WriteRunView(Options(dir.path()));
    FAIL() << "a log without joint columns was accepted";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("log.csv: no column 'q_heel_x' for joint 'heel_x' of model 'asimo_size_humanoid'"),
              std::string::npos) << message;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "view.html")) << "nothing written for a bad input";
}

TEST(RunView, ANonNumericJointValueNamesItsLine) {
  const pointguard::testing::ScratchDir dir;
  std::string header = "t_ns";
  std::string row = "0";
  for (const control::Joint& joint : Humanoid().joints()) {
    header += ",q_" + joint.name;
    row += joint.name == "r_elbow" ? ",abc" : ",0";
  }
  dir.Write("log.csv", header + "\n" + row + "\n");
  try {
    WriteRunView(Options(dir.path()));
    FAIL() << "a log with a non-numeric joint value was accepted";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("log.csv"), std::string::npos) << message;
    EXPECT_NE(message.find("q_r_elbow"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace pointguard::app::view
