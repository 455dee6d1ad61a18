// The paper's eight experiments (Sec. IV-B) as scenario specifications, and the random trials.
// Positions are in W, which coincides with the heel frame B at the start (x forward, y left,
// z up; README "Coordinate systems"). The humanoid's geometry is in robot_sim/models/humanoid.yaml:
// shoulders at (0, -+0.17, 1.00), the abdomen a 0.10 m capsule about z 0.69-0.73, the pelvis
// at z 0.60, the thighs at y -+0.08 from 0.56 down to 0.33, the camera about (0.09, 0, 1.19).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "pointguard/robot_sim/scenario.h"

#include "pointguard/control/collision_world.h"
#include "pointguard/control/kinematics.h"

namespace pointguard::robot_sim {
namespace {

using control::Hand;
using Eigen::Vector3d;

constexpr ScenarioInfo kCatalog[] = {
    {"target_inside_body", "exp. 1: the right target is inside the body; the arm stops outside it"},
    {"arms_crossing", "exp. 2: targets that make the arms cross; the forearms settle about d_b apart"},
    {"trajectory_through_body", "exp. 3: the straight line to the target passes through the body (Fig. 7)"},
    {"walking", "exp. 4: a target fixed 0.8 m ahead while walking 1.5 m forward (Fig. 8)"},
    {"extreme_posture", "exp. 5: right target far left, left target far right (Fig. 9)"},
    {"interactive_arc", "exp. 6: two targets moving counter-clockwise on arcs, updated at 10 Hz (Fig. 10)"},
    {"body_schema", "exp. 7: a 20 cm object held in the right hand is avoided like a segment (Fig. 11a)"},
    {"occlusion_avoidance", "exp. 8: the arms keep out of the camera's line of sight (Fig. 11b)"},
};

TargetEvent At(double t, Hand hand, double x, double y, double z) { return {t, hand, Vector3d(x, y, z), false}; }

// Target updates at `rate_hz` along a circular arc in the plane x = centre.x(), seen from the
// robot: angle 0 is the robot's right (-y), growing counter-clockwise towards up (+z).
void AddArc(std::vector<TargetEvent>& events, Hand hand, const Vector3d& centre, double radius,
            double angle0, double angular_speed, double t0, double t1, double rate_hz) {
  for (double t = t0; t <= t1 + 1e-9; t += 1.0 / rate_hz) {
    const double a = angle0 + angular_speed * (t - t0);
    events.push_back({t, hand, centre + radius * Vector3d(0.0, -std::cos(a), std::sin(a)), false});
  }
}

// The catalogue's targets and the random kinds are placed for the native humanoid. Another
// robot gets them scaled about the floor point under B by the ratio of its camera height at
// rest to the native's, so they land at the same places on its body. The native keeps its
// coordinates exactly (the tolerance absorbs FK rounding only).
constexpr double kNativeCameraHeightM = 1.171322423342094;  // humanoid.yaml at rest
double BodyScale(const control::RobotModel& model) {
  if (model.camera().point < 0) return 1.0;
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, model.rest_configuration(), ws);
  const control::BodyPoint& camera = model.points()[static_cast<size_t>(model.camera().point)];
  const double scale = ws.PointInWorld(camera.link, camera.p_LP).z() / kNativeCameraHeightM;
  return std::abs(scale - 1.0) < 1e-9 ? 1.0 : scale;
}

void ScaleTargets(ScenarioSpec& s, double scale) {
  for (TargetEvent& e : s.events) e.p_W *= scale;
}

}  // namespace

std::span<const ScenarioInfo> ScenarioCatalog() { return kCatalog; }

ScenarioSpec MakeScenario(std::string_view name, const control::RobotModel& model) {
  ScenarioSpec s;
  s.name = std::string(name);
  for (const ScenarioInfo& info : kCatalog) {
    if (name == info.name) s.description = info.summary;
  }
  if (name == "target_inside_body") {
    // Inside the abdomen, a little right of centre: the closest outside point is on its front.
    s.duration = 5.0;
    s.events = {At(0.0, Hand::kRight, 0.03, -0.04, 0.72)};
  } else if (name == "arms_crossing") {
    s.duration = 6.0;
    s.events = {At(0.0, Hand::kRight, 0.30, 0.12, 0.80), At(0.0, Hand::kLeft, 0.30, -0.12, 0.84)};
  } else if (name == "trajectory_through_body") {
    // First bring the hand in front of the belly, then command a target beside the right
    // thigh: the hand swept along the straight line between them cuts through the front of the
    // pelvis and the thigh, so the arm must go around them (the paper's Fig. 6).
    s.duration = 7.0;
    s.events = {At(0.0, Hand::kRight, 0.25, 0.05, 0.60), At(2.0, Hand::kRight, -0.06, -0.25, 0.48)};
  } else if (name == "walking") {
    s.duration = 9.5;
    s.walk = WalkCommand{};
    s.events = {At(0.0, Hand::kRight, 0.80, -0.17, 0.85)};
  } else if (name == "extreme_posture") {
    s.duration = 5.0;
    s.events = {At(0.0, Hand::kRight, 0.2, 2.0, 1.0), At(0.0, Hand::kLeft, 0.2, -2.0, 1.0)};
  } else if (name == "interactive_arc") {
    // One circle in front of the chest, the targets on opposite sides: as they turn, the right
    // target rises and crosses to the left while the left one sinks and crosses to the right,
    // so the hands come close (the paper's Fig. 10c) before the arcs separate them again.
    s.duration = 12.0;
    AddArc(s.events, Hand::kRight, Vector3d(0.32, 0.0, 0.88), 0.18, 0.0, 0.3, 0.0, 11.0, 10.0);
    AddArc(s.events, Hand::kLeft, Vector3d(0.32, 0.0, 0.88), 0.18, std::numbers::pi, 0.3, 0.0, 11.0, 10.0);
  } else if (name == "body_schema") {
    // A 20 cm baton held across the right hand's tip, carried across the chest to the left.
    s.duration = 6.0;
    s.object = HeldObject{Hand::kRight, {Vector3d(0.0, -0.10, -0.12), Vector3d(0.0, 0.10, -0.12), 0.03}};
    s.events = {At(0.0, Hand::kRight, 0.22, 0.10, 0.88), At(3.0, Hand::kRight, 0.20, 0.05, 0.65)};
  } else if (name == "occlusion_avoidance") {
    // The right hand first rises in front of the face, 9 cm above the line of sight to the
    // target it gets next; the straight path to that target then runs along and into the
    // line of sight (the camera would see the hand instead of the target) until the last
    // 15 cm, where the gaze capsule switches off for grasping.
    s.duration = 6.0;
    s.gaze_capsules = true;
    s.events = {At(0.0, Hand::kRight, 0.234, -0.035, 1.20), At(2.0, Hand::kRight, 0.50, -0.10, 0.95)};
  } else {
    std::string known;
    for (const ScenarioInfo& info : kCatalog) known += (known.empty() ? "" : ", ") + std::string(info.name);
    throw std::runtime_error("unknown scenario '" + std::string(name) + "' (known: " + known +
                             "; or give a scenario file, e.g. robot_sim/scenarios/example.yaml)");
  }
  ScaleTargets(s, BodyScale(model));
  return s;
}

}  // namespace pointguard::robot_sim

namespace pointguard::robot_sim {
namespace {

// A point of one of the random target kinds for `hand` (side = -1 right, +1 left).
Vector3d RandomPoint(std::mt19937_64& rng, int kind, double side) {
  auto U = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  switch (kind) {
    case 0:  // inside the body: abdomen, pelvis or chest
      return {U(-0.08, 0.08), U(-0.08, 0.08), U(0.58, 0.98)};
    case 1:  // crossing: in front, on the other arm's side
      return {U(0.05, 0.40), -side * U(0.02, 0.35), U(0.55, 1.30)};
    case 2: {  // far outside the reach, in any direction; now and then absurdly far
      const Vector3d direction = Vector3d(U(-1, 1), U(-1, 1), U(-1, 1)).normalized();
      const double distance = U(0.0, 1.0) < 0.1 ? 1e6 : U(1.0, 3.0);
      return Vector3d(0.0, side * 0.17, 1.0) + distance * direction;
    }
    case 3:  // low and behind: beside the hips and thighs, behind the back
      return {U(-0.35, 0.05), side * U(0.0, 0.35), U(0.25, 0.85)};
    default:  // in front within reach
      return {U(0.10, 0.50), side * U(-0.05, 0.40), U(0.60, 1.40)};
  }
}

}  // namespace

ScenarioSpec MakeRandomTrial(std::uint64_t seed, const control::RobotModel& model) {
  std::mt19937_64 rng(seed);
  auto U = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  ScenarioSpec s;
  s.name = "random_" + std::to_string(seed);
  s.description = "random trial";
  s.seed = seed;
  s.duration = 3.0;

  // A random collision-free initial posture: every non-heel joint within 60 % of its half-range
  // about its centre (torso 50 %), with every pair at least 2 cm apart.
  control::KinematicsWorkspace ws(model);
  control::CollisionWorld world(model, 0, 0, 0);
  control::CollisionReport report(64);
  for (int attempt = 0; attempt < 500; ++attempt) {
    Eigen::VectorXd q = model.rest_configuration();
    for (int j = 0; j < model.num_joints(); ++j) {
      const control::Joint& joint = model.joint(j);
      if (joint.role == control::JointRole::kBase) continue;
      const double fraction = joint.role == control::JointRole::kBody ? 0.5 : 0.6;
      const double half = 0.5 * (joint.upper - joint.lower);
      q[j] = std::clamp(joint.centre + fraction * half * U(-1.0, 1.0), joint.lower, joint.upper);
    }
    control::ForwardKinematics(model, q, ws);
    world.UpdatePoses(ws);
    world.Evaluate(0.0, report);
    if (report.closest.distance > 0.02) {
      for (int j = 0; j < model.num_joints(); ++j) {
        if (model.joint(j).role != control::JointRole::kBase) s.initial[model.joint(j).name] = q[j];
      }
      break;
    }
  }

  if (U(0.0, 1.0) < 0.3) {
    WalkCommand walk;
    walk.distance = U(0.3, 1.5);
    walk.step_length = U(0.15, 0.25);
    walk.step_period = U(0.6, 1.0);
    walk.start_time = U(0.0, 1.0);
    s.walk = walk;
    WalkingPattern pattern(model, walk);
    s.duration = std::min(8.0, std::max(s.duration, pattern.end_time() + 0.5));
  }

  for (const Hand hand : control::kHands) {
    const double side = hand == Hand::kRight ? -1.0 : 1.0;
    const int changes = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int c = 0; c < changes; ++c) {
      const double t = c == 0 ? U(0.0, 0.3) : U(0.3, 0.7 * s.duration);
      const double kind_draw = U(0.0, 1.0);
      if (kind_draw < 0.04) {
        s.events.push_back({t, hand, Vector3d(std::nan(""), 0.0, 1.0), false});  // must be rejected
        continue;
      }
      const int kind = std::uniform_int_distribution<int>(0, 5)(rng);
      if (kind == 5) {  // moving: an arc updated at 10 Hz until the end
        const Vector3d centre = RandomPoint(rng, 4, side);
        AddArc(s.events, hand, centre, U(0.05, 0.25), U(0.0, 2.0 * std::numbers::pi),
               (U(0.0, 1.0) < 0.5 ? -1.0 : 1.0) * U(0.2, 1.5), t, s.duration, 10.0);
        break;  // the arc runs to the end
      }
      s.events.push_back({t, hand, RandomPoint(rng, kind, side), false});
    }
  }
  ScaleTargets(s, BodyScale(model));
  std::stable_sort(s.events.begin(), s.events.end(), [](const TargetEvent& a, const TargetEvent& b) { return a.t < b.t; });
  return s;
}

}  // namespace pointguard::robot_sim
