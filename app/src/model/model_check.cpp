#include "pointguard/app/model/model_check.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/control/controller.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_model/collision_matrix.h"
#include "pointguard/robot_model/import.h"
#include "pointguard/robot_model/mesh.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;
using control::Primitive;
using Eigen::Vector3d;
using nlohmann::json;

struct Loaded {
  control::RobotDescription description;
  std::optional<robot_model::ImportReport> report;  // URDF imports only
};

Loaded Load(const fs::path& file) {
  if (robot_model::IsRobotFile(file)) {
    robot_model::ImportedRobot robot = robot_model::ImportRobot(file);
    return {std::move(robot.description), std::move(robot.report)};
  }
  return {robot_sim::LoadRobotDescription(file), std::nullopt};
}

// A mesh silhouette in W, as triangles.
struct Outline {
  std::vector<std::array<Vector3d, 3>> triangles;
};

std::vector<Outline> Outlines(const robot_model::ImportReport& report, const control::RobotModel& model,
                              const control::KinematicsWorkspace& ws) {
  std::vector<Outline> out;
  for (const robot_model::ElementFit& fit : report.fits) {
    if (fit.source != "mesh") continue;
    const robot_model::Mesh mesh = robot_model::LoadMesh(fit.mesh);
    const Eigen::Isometry3d X_WE = ws.X_WL(model.JointIndex(fit.control_link)) * fit.X_CE;
    Outline o;
    for (const auto& t : mesh.triangles) {
      std::array<Vector3d, 3> tri;
      for (size_t k = 0; k < 3; ++k) tri[k] = X_WE * mesh.vertices[static_cast<size_t>(t[k])].cwiseProduct(fit.scale);
      o.triangles.push_back(tri);
    }
    out.push_back(std::move(o));
  }
  return out;
}

// Front (looking along -x: image right is +y) and side (looking along +y: image right is +x)
// orthographic views, side by side, the capsules over grey mesh silhouettes.
void DrawViews(const fs::path& png, const control::RobotModel& model, const control::KinematicsWorkspace& ws,
               const std::vector<Outline>& outlines, const std::string& title) {
  std::vector<Primitive> world;
  for (const control::Segment& s : model.segments()) {
    for (Primitive p : s.primitives) {
      p.a = ws.X_WL(s.link) * p.a;
      p.b = ws.X_WL(s.link) * p.b;
      world.push_back(p);
    }
  }
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Primitive& p : world) {
    lo = lo.cwiseMin(p.a.cwiseMin(p.b) - Vector3d::Constant(p.radius));
    hi = hi.cwiseMax(p.a.cwiseMax(p.b) + Vector3d::Constant(p.radius));
  }
  const int panel_w = 520, panel_h = 760, margin = 30;
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y()}) + 0.05;
  const double scale = std::min((panel_w - 2.0 * margin) / extent, (panel_h - 2.0 * margin - 30) / (hi.z() - lo.z()));
  cv::Mat image(panel_h, 2 * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int view = 0; view < 2; ++view) {
    const int horizontal = view == 0 ? 1 : 0;  // y for the front view, x for the side view
    const double centre_h = 0.5 * (lo[horizontal] + hi[horizontal]);
    auto project = [&](const Vector3d& p) {
      return cv::Point2d(view * panel_w + 0.5 * panel_w + scale * (p[horizontal] - centre_h),
                         panel_h - margin - scale * (p.z() - lo.z()));
    };
    cv::Mat layer = image.clone();
    for (const Outline& o : outlines) {
      for (const auto& t : o.triangles) {
        const cv::Point pts[3] = {project(t[0]), project(t[1]), project(t[2])};
        cv::fillConvexPoly(layer, pts, 3, cv::Scalar(190, 190, 190), cv::LINE_AA);
      }
    }
    cv::addWeighted(layer, 1.0, image, 0.0, 0.0, image);
    cv::Mat capsules = image.clone();
    for (const Primitive& p : world) {
      const cv::Point2d a = project(p.a), b = project(p.b);
      const int r = std::max(1, static_cast<int>(std::lround(scale * p.radius)));
      cv::line(capsules, a, b, cv::Scalar(200, 120, 40), 2 * r, cv::LINE_AA);
      cv::circle(capsules, a, r, cv::Scalar(200, 120, 40), cv::FILLED, cv::LINE_AA);
      cv::circle(capsules, b, r, cv::Scalar(200, 120, 40), cv::FILLED, cv::LINE_AA);
    }
    cv::addWeighted(capsules, 0.45, image, 0.55, 0.0, image);
    for (const Primitive& p : world) {  // outlines, so overlapping capsules stay readable
      const cv::Point2d a = project(p.a), b = project(p.b);
      const double r = scale * p.radius;
      cv::circle(image, a, static_cast<int>(std::lround(r)), cv::Scalar(150, 70, 20), 1, cv::LINE_AA);
      cv::circle(image, b, static_cast<int>(std::lround(r)), cv::Scalar(150, 70, 20), 1, cv::LINE_AA);
      const cv::Point2d d = b - a;
      const double len = std::hypot(d.x, d.y);
      if (len > 1e-9) {
        const cv::Point2d n(-d.y / len * r, d.x / len * r);
        cv::line(image, a + n, b + n, cv::Scalar(150, 70, 20), 1, cv::LINE_AA);
        cv::line(image, a - n, b - n, cv::Scalar(150, 70, 20), 1, cv::LINE_AA);
      }
    }
    cv::putText(image, title + (view == 0 ? ": front (y right)" : ": side (x right)"),
                cv::Point(view * panel_w + 12, 24), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    cv::line(image, cv::Point(view * panel_w, 0), cv::Point(view * panel_w, panel_h), cv::Scalar(200, 200, 200));
  }
  if (!cv::imwrite(png.string(), image)) throw std::runtime_error(png.string() + ": cannot write the image");
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json Vec(const Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

json RunModelCheck(const ModelCheckOptions& options) {
  const Loaded loaded = Load(options.model);
  const control::RobotModel model = [&] {
    try {
      return control::RobotModel(loaded.description);
    } catch (const control::ModelError& e) {
      throw std::runtime_error(options.model.string() + ": " + e.what());
    }
  }();
  std::error_code error;
  fs::create_directories(options.out, error);
  if (error) throw std::runtime_error(options.out.string() + ": cannot create the output directory (" + error.message() + ")");

  json j;
  j["model"] = options.model.string();
  j["name"] = model.name();
  j["format"] = loaded.report ? "robot_file" : "native";
  int dof = 0;
  json groups = json::object();
  for (const control::Joint& joint : model.joints()) {
    if (joint.group != "heel") ++dof;
    groups[joint.group].push_back(joint.name);
  }
  j["dof"] = dof;
  j["joints"] = model.num_joints();
  j["groups"] = groups;
  j["segments"] = model.segments().size();
  size_t primitives = 0;
  for (const control::Segment& s : model.segments()) primitives += s.primitives.size();
  j["primitives"] = primitives;
  j["pairs"] = model.collision_pairs().size();

  // Rest clearance over the pairs the controller checks.
  const Eigen::VectorXd q0 = model.rest_configuration();
  double rest_min = std::numeric_limits<double>::infinity();
  std::string closest;
  for (const control::SegmentPair& pair : model.collision_pairs()) {
    const double d = robot_model::SegmentDistanceAt(model, q0, pair.a, pair.b);
    if (d < rest_min) {
      rest_min = d;
      closest = model.segments()[static_cast<size_t>(pair.a)].name + " / " + model.segments()[static_cast<size_t>(pair.b)].name;
    }
  }
  j["rest_min_distance_m"] = std::isfinite(rest_min) ? json(rest_min) : json(nullptr);
  j["rest_closest_pair"] = closest;
  j["d_a"] = model.parameters().d_a;
  j["d_b"] = model.parameters().d_b;

  json skipped = json::object();
  json fits = json::array();
  std::vector<double> ratios;
  int enclosing = 0;
  json warnings = json::array();
  if (loaded.report) {
    const robot_model::ImportReport& r = *loaded.report;
    for (int k = 0; k < robot_model::kNumSkipReasons; ++k) {
      const auto reason = static_cast<robot_model::SkipReason>(k);
      skipped[robot_model::SkipReasonName(reason)] = r.matrix.Count(reason);
    }
    j["matrix_active_pairs"] = r.matrix.active.size();
    j["matrix_samples"] = r.matrix.samples;
    json contact = json::array();
    for (const auto& [a, b] : r.matrix.in_contact_at_rest) contact.push_back({a, b});
    j["in_contact_at_rest"] = contact;
    for (const robot_model::ElementFit& f : r.fits) {
      fits.push_back({{"link", f.link},
                      {"element", f.element},
                      {"source", f.source},
                      {"vertices", f.vertices},
                      {"enclosed_fraction", f.enclosed_fraction},
                      {"volume_ratio", f.volume_ratio},
                      {"hull_volume_m3", f.hull_volume},
                      {"fit_volume_m3", f.fit_volume},
                      {"primitives", f.primitives}});
      if (f.enclosed_fraction == 1.0) ++enclosing;
      if (f.volume_ratio > 0.0) ratios.push_back(f.volume_ratio);
    }
    json caps = json::array();
    for (const robot_model::VelocityCap& c : r.velocity_caps) caps.push_back({{"joint", c.joint}, {"urdf", c.urdf}, {"used", c.used}});
    j["velocity_caps"] = caps;
    j["continuous_joints"] = r.continuous_joints;
    j["base_height_m"] = r.base_height;
    j["camera_optical_axis_L"] = Vec(r.optical_axis_L);
    json segment_links = json::object();
    for (const auto& [segment, links] : r.segment_links) segment_links[segment] = links;
    j["segment_links"] = segment_links;
    for (const std::string& w : r.warnings) warnings.push_back(w);
  }
  j["pairs_skipped"] = skipped;
  j["fit"] = fits;
  j["fits_enclosing"] = enclosing;
  j["median_volume_ratio"] = Median(ratios);
  j["max_volume_ratio"] = ratios.empty() ? 0.0 : *std::max_element(ratios.begin(), ratios.end());
  j["warnings"] = warnings;
  json pairs = json::array();
  for (const control::SegmentPair& p : model.collision_pairs()) {
    pairs.push_back({model.segments()[static_cast<size_t>(p.a)].name, model.segments()[static_cast<size_t>(p.b)].name});
  }
  j["pair_list"] = pairs;

  // Can today's controller drive it? Construct it and take one step from rest.
  json controller;
  try {
    control::Controller c(model, control::ControllerConfig::FromModel(model));
    const control::StepResult& step = c.Step(q0);
    controller["constructs"] = true;
    controller["step_status"] = control::StepStatusName(step.status);
    controller["rest_d_m"] = std::isfinite(step.d) ? json(step.d) : json(nullptr);
    controller["rest_zone"] = control::ZoneName(step.zone);
  } catch (const std::exception& e) {
    controller["constructs"] = false;
    controller["error"] = e.what();
  }
  j["controller"] = controller;

  {
    std::ofstream out(options.out / "model.json");
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error((options.out / "model.json").string() + ": cannot write");
  }
  if (options.image) {
    control::KinematicsWorkspace ws(model);
    control::ForwardKinematics(model, q0, ws);
    const std::vector<Outline> outlines = loaded.report ? Outlines(*loaded.report, model, ws) : std::vector<Outline>{};
    DrawViews(options.out / "model.png", model, ws, outlines, model.name());
  }
  return j;
}

}  // namespace pointguard::app
