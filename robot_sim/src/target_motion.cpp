#include "pointguard/robot_sim/target_motion.h"

#include "pointguard/control/kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace pointguard::robot_sim {

Eigen::VectorXd GeneratePosture(const control::RobotModel& model) {
  bool native = true;
  for (const auto& [joint, value] : kGeneratePosture) native = native && model.FindJoint(joint) >= 0;
  if (native) return RestWith(model, kGeneratePosture);
  Eigen::VectorXd q = model.rest_configuration();
  const control::KinematicsWorkspace ws(model);
  const Eigen::Vector3d y_W = ws.X_WL(model.base_link()).linear().col(1);
  int tilt = -1;
  double best = 0.0;
  for (int j = 0; j < model.num_joints(); ++j) {
    if (model.joint(j).role != control::JointRole::kGaze || model.joint(j).type != control::JointType::kRevolute) continue;
    const double alignment = std::abs(ws.axis_W(j).dot(y_W));
    if (alignment > best) {
      best = alignment;
      tilt = j;
    }
  }
  if (tilt < 0) return q;
  // A positive turn about +y takes the forward x towards -z, down.
  constexpr double kTiltDown = 0.35;  // rad, as kGeneratePosture
  const control::Joint& joint = model.joint(tilt);
  q[tilt] = std::clamp(q[tilt] + (ws.axis_W(tilt).dot(y_W) > 0.0 ? kTiltDown : -kTiltDown), joint.lower, joint.upper);
  return q;
}

namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kWalkStepS = 0.01;

// The reachable workspace in front of the chest the targets stay in [m, in B].
const Vector3d kBoxLow(0.45, -0.35, 0.65);
const Vector3d kBoxHigh(1.10, 0.35, 1.10);

// Standard normal samples from a 64-bit Mersenne Twister by Box-Muller, so that a seed gives
// the same walk with every standard library (std::normal_distribution is unspecified).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    constexpr double kScale = 1.0 / 18446744073709551616.0;  // 2^-64
    const double u1 = (static_cast<double>(engine_()) + 0.5) * kScale;
    const double u2 = (static_cast<double>(engine_()) + 0.5) * kScale;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  Vector3d Vector() {
    const double x = (*this)(), y = (*this)();
    return {x, y, (*this)()};
  }

 private:
  std::mt19937_64 engine_;
};

// 0 -> 1 with zero speed at both ends.
double Ease(double s) { return 0.5 * (1.0 - std::cos(kPi * std::clamp(s, 0.0, 1.0))); }

}  // namespace

const std::vector<std::string>& TargetMotion::Names() {
  static const std::vector<std::string> kNames = {"arc", "static", "random_walk", "fast", "occluded",
                                                     "step_away"};
  return kNames;
}

TargetMotion::TargetMotion(std::string_view scenario, std::uint64_t seed, double duration_s,
                           const Vector3d& p_BC, const Vector3d& p_B_occluder, const Vector3d& zhat_BC)
    : name_(scenario),
      duration_s_(duration_s),
      p_BC_(p_BC),
      p_B_occluder_(p_B_occluder),
      zhat_BC_(zhat_BC.normalized()) {
  const auto& names = Names();
  if (std::find(names.begin(), names.end(), name_) == names.end()) {
    std::string list;
    for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
    throw std::invalid_argument("scenario '" + name_ + "' is unknown (" + list + ")");
  }
  if (!(duration_s > 0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("duration " + std::to_string(duration_s) + " s is not positive");
  }
  if (name_ == "step_away") {
    Gaussian noise(seed);
    for (std::size_t i = 0; i < 2; ++i) {
      sway_phase_[i] = 2 * kPi * Vector3d(noise(), noise(), noise());
      tilt_[i] = (0.15 * noise.Vector()).cwiseMax(-0.35).cwiseMin(0.35);
    }
    return;
  }
  if (name_ != "random_walk") return;

  // A damped second-order walk (acceleration noise) per target: smooth, like a hand, and
  // bounded by a spring to its start plus reflection at the workspace box.
  Gaussian noise(seed);
  constexpr double kStiffness = 1.5;      // [1/s^2] pull back to the start
  constexpr double kDamping = 2.0;        // [1/s]
  constexpr double kAcceleration = 0.45;  // [m/s^2/sqrt(Hz)] noise density
  constexpr double kTiltRate = 0.6;       // [1/s] tilt mean reversion
  constexpr double kTiltNoise = 0.35;     // [rad/sqrt(s)]
  constexpr double kMaxTilt = 0.5;        // [rad]
  const std::array<Vector3d, 2> start = {Vector3d(0.70, -0.15, 0.86), Vector3d(0.74, 0.16, 0.96)};
  std::array<Pose, 2> pose = {Pose{start[0], Vector3d::Zero()}, Pose{start[1], Vector3d::Zero()}};
  std::array<Vector3d, 2> velocity = {Vector3d::Zero(), Vector3d::Zero()};
  const std::size_t steps = static_cast<std::size_t>(std::ceil(duration_s / kWalkStepS)) + 1;
  walk_.reserve(steps);
  const double sqrt_dt = std::sqrt(kWalkStepS);
  for (std::size_t step = 0; step < steps; ++step) {
    walk_.push_back(pose);
    for (std::size_t i = 0; i < 2; ++i) {
      velocity[i] += (-kStiffness * (pose[i].p_BT - start[i]) - kDamping * velocity[i]) * kWalkStepS +
                     kAcceleration * sqrt_dt * noise.Vector();
      pose[i].p_BT += velocity[i] * kWalkStepS;
      for (int axis = 0; axis < 3; ++axis) {
        if (pose[i].p_BT[axis] < kBoxLow[axis] || pose[i].p_BT[axis] > kBoxHigh[axis]) {
          pose[i].p_BT[axis] = std::clamp(pose[i].p_BT[axis], kBoxLow[axis], kBoxHigh[axis]);
          velocity[i][axis] = -velocity[i][axis];
        }
      }
      pose[i].tilt += -kTiltRate * pose[i].tilt * kWalkStepS + kTiltNoise * sqrt_dt * noise.Vector();
      pose[i].tilt = pose[i].tilt.cwiseMax(-kMaxTilt).cwiseMin(kMaxTilt);
    }
  }
}

std::array<TargetMotion::Pose, 2> TargetMotion::At(double t) const {
  t = std::clamp(t, 0.0, duration_s_);
  const double T = duration_s_;
  if (name_ == "arc") {
    // One circle for both, seen from the robot: angle in the (right, up) = (-y, z) plane.
    const Vector3d centre(0.72, 0.0, 0.92);
    constexpr double kRadius = 0.2;
    constexpr double kSweep = 130 * kPi / 180;
    const auto on_arc = [&](double theta, double phase) {
      const Vector3d p(centre.x() + 0.1 * std::sin(theta), centre.y() - kRadius * std::cos(theta),
                       centre.z() + kRadius * std::sin(theta));
      const Vector3d tilt(0.25 * std::sin(0.6 * t + phase), 0.2 * std::cos(0.5 * t + phase),
                          0.15 * std::sin(0.4 * t + phase));
      return Pose{p, tilt};
    };
    const double s = Ease(t / T);
    return {on_arc(-25 * kPi / 180 + kSweep * s, 0.0), on_arc(155 * kPi / 180 + kSweep * s, 2.0)};
  }
  if (name_ == "static") {
    return {Pose{Vector3d(0.70, -0.14, 0.86), Vector3d(0.2, -0.15, 0.1)},
            Pose{Vector3d(0.78, 0.16, 0.98), Vector3d(-0.15, 0.25, -0.2)}};
  }
  if (name_ == "fast") {
    const auto lissajous = [&](const Vector3d& centre, double phase) {
      const double w = 2 * kPi;
      const Vector3d p = centre + Vector3d(0.08 * std::sin(w * 0.9 * t + phase), 0.16 * std::sin(w * 0.7 * t + 2 * phase),
                                           0.12 * std::sin(w * 1.1 * t + 1 + phase));
      const Vector3d tilt(0.45 * std::sin(w * 1.0 * t + phase), 0.35 * std::sin(w * 0.8 * t + 1 + phase),
                          0.3 * std::sin(w * 0.6 * t + 2 + phase));
      return Pose{p, tilt};
    };
    return {lissajous(Vector3d(0.72, -0.13, 0.88), 0.0), lissajous(Vector3d(0.76, 0.14, 0.95), 1.3)};
  }
  if (name_ == "occluded") {
    // Sweeps sideways through the line of sight to the hand, 1.9 times as far as the hand,
    // from the left of the image to its right.
    const Vector3d behind = p_BC_ + 1.9 * (p_B_occluder_ - p_BC_);
    const double y = 0.3 * std::cos(kPi * t / T);
    return {Pose{behind + Vector3d(0, y, 0), Vector3d(0.15, 0.1, 0.0)},
            Pose{Vector3d(0.80, 0.20, 1.00), Vector3d(-0.1, 0.2, -0.1)}};
  }
  if (name_ == "step_away") {
    // Side by side across the line of sight: the right hand's target on the image's right.
    const Vector3d right = (-Vector3d::UnitY() - (-Vector3d::UnitY()).dot(zhat_BC_) * zhat_BC_).normalized();
    const Vector3d down = zhat_BC_.cross(right);
    const double d = StepAwayDistance(t, T);
    std::array<Pose, 2> pose;
    for (std::size_t i = 0; i < 2; ++i) {
      const Vector3d& phase = sway_phase_[i];
      // A held card sways by a few millimetres at about 1 Hz.
      const Vector3d sway(0.003 * std::sin(2 * kPi * 0.9 * t + phase.x()),
                          0.003 * std::sin(2 * kPi * 0.7 * t + phase.y()),
                          0.004 * std::sin(2 * kPi * 0.5 * t + phase.z()));
      const double side = i == 0 ? 0.12 : -0.12;
      pose[i].p_BT = p_BC_ + d * zhat_BC_ + side * right + 0.05 * down + sway;
      pose[i].tilt = tilt_[i] + 0.03 * Vector3d(std::sin(1.1 * t + phase.x()), std::sin(0.8 * t + phase.y()), 0);
    }
    return pose;
  }
  // random_walk
  const double index = t / kWalkStepS;
  const std::size_t i0 = std::min(static_cast<std::size_t>(index), walk_.size() - 1);
  const std::size_t i1 = std::min(i0 + 1, walk_.size() - 1);
  const double a = std::clamp(index - static_cast<double>(i0), 0.0, 1.0);
  std::array<Pose, 2> pose;
  for (std::size_t k = 0; k < 2; ++k) {
    pose[k].p_BT = (1 - a) * walk_[i0][k].p_BT + a * walk_[i1][k].p_BT;
    pose[k].tilt = (1 - a) * walk_[i0][k].tilt + a * walk_[i1][k].tilt;
  }
  return pose;
}

double TargetMotion::StepAwayDistance(double t_s, double duration_s) {
  constexpr int kSteps = 9;         // 1.0, 1.25, ..., 3.0 m
  constexpr double kMoveS = 0.2;    // each step is taken in this long [s]
  const double dwell = duration_s / kSteps;
  const double s = std::clamp(t_s, 0.0, duration_s) / dwell;
  const int step = std::min(kSteps - 1, static_cast<int>(s));
  const double into_step_s = (s - step) * dwell;
  // The move to the next step ends as the step's dwell does.
  double d = 1.0 + 0.25 * step;
  if (step < kSteps - 1) d += 0.25 * Ease((into_step_s - (dwell - kMoveS)) / kMoveS);
  return d;
}

Eigen::Isometry3d TargetMotion::Facing(const Pose& pose) const {
  // Face the camera: z_T from the camera to the tag, x_T along the image's right (-y_B).
  const Vector3d z = (pose.p_BT - p_BC_).normalized();
  const Vector3d x = (-Vector3d::UnitY() - (-Vector3d::UnitY()).dot(z) * z).normalized();
  Eigen::Matrix3d R_BF;
  R_BF << x, z.cross(x), z;
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  const double angle = pose.tilt.norm();
  X_BT.linear() = angle > 0 ? Eigen::Matrix3d(R_BF * Eigen::AngleAxisd(angle, pose.tilt / angle).toRotationMatrix())
                            : R_BF;
  X_BT.translation() = pose.p_BT;
  return X_BT;
}

std::array<Eigen::Isometry3d, 2> TargetMotion::Poses(double t_s) const {
  const std::array<Pose, 2> pose = At(t_s);
  return {Facing(pose[0]), Facing(pose[1])};
}

}  // namespace pointguard::robot_sim
