#include "pointguard/robot_sim/walking.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace pointguard::robot_sim {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

int FindJointOrThrow(const control::RobotModel& model, const char* name) {
  const int j = model.FindJoint(name);
  if (j < 0) throw std::runtime_error(std::string("walking pattern: the model has no joint '") + name + "'");
  return j;
}

const control::Segment& SegmentOrThrow(const control::RobotModel& model, const std::string& name) {
  const int s = model.FindSegment(name);
  if (s < 0) throw std::runtime_error("walking pattern: the model has no segment '" + name + "'");
  return model.segments()[static_cast<size_t>(s)];
}

constexpr double kRigidFootHalfWidth = 0.1;  // m

// Rotation about B's y axis taking the downward vertical to (-sin theta, 0, -cos theta).
Eigen::Matrix3d Pitch(double theta) { return Eigen::AngleAxisd(theta, Vector3d::UnitY()).toRotationMatrix(); }

// The angle theta with Pitch(theta) * (0, 0, -1) along (dx, dz).
double PitchTowards(double dx, double dz) { return std::atan2(-dx, -dz); }

// The rigid motion that rotates by R about p_from and carries p_from to p_to.
Isometry3d RotationAbout(const Vector3d& p_to, const Eigen::Matrix3d& R, const Vector3d& p_from) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p_to - R * p_from;
  return X;
}

}  // namespace

WalkingPattern::WalkingPattern(const control::RobotModel& model, const WalkCommand& command, double x0, double y0,
                               double yaw0)
    : command_(command), x0_(x0), y0_(y0), yaw0_(yaw0) {
  if (!(command.distance >= 0.0) || !(command.step_length > 0.0) || !(command.step_period > 0.0) ||
      !(command.step_height >= 0.0) || !std::isfinite(command.start_time)) {
    throw std::runtime_error("walking pattern: distance >= 0, step_length > 0, step_period > 0 required");
  }
  heel_x_ = FindJointOrThrow(model, "heel_x");
  heel_y_ = FindJointOrThrow(model, "heel_y");
  heel_yaw_ = FindJointOrThrow(model, "heel_yaw");
  // Steps alternate feet; the last one brings the trailing foot beside the leading one.
  num_steps_ = command.distance > 0.0 ? static_cast<int>(std::ceil(command.distance / command.step_length - 1e-9)) + 1 : 0;
  const char* sides[2] = {"r_", "l_"};
  poses_legs_ = true;
  for (const char* side : sides) {
    for (const char* part : {"thigh", "lower_leg", "foot"}) poses_legs_ = poses_legs_ && model.FindSegment(std::string(side) + part) >= 0;
  }
  for (int i = 0; i < 2; ++i) {
    Leg& leg = legs_[static_cast<size_t>(i)];
    if (!poses_legs_) {
      // Rigid legs: the feet are drawn a nominal hip half-width either side of B.
      leg.p_BH = Vector3d(0.0, i == 0 ? -kRigidFootHalfWidth : kRigidFootHalfWidth, 0.0);
      continue;
    }
    const std::string side = sides[i];
    const control::Segment& thigh = SegmentOrThrow(model, side + "thigh");
    const control::Segment& lower = SegmentOrThrow(model, side + "lower_leg");
    const control::Segment& foot = SegmentOrThrow(model, side + "foot");
    leg.thigh = model.FindSegment(side + "thigh");
    leg.lower_leg = model.FindSegment(side + "lower_leg");
    leg.foot = model.FindSegment(side + "foot");
    const control::Primitive& t = thigh.primitives.front();
    const control::Primitive& l = lower.primitives.front();
    const control::Primitive& f = foot.primitives.front();
    leg.p_BH = t.a;
    leg.p_BK0 = 0.5 * (t.b + l.a);
    leg.p_BA0 = Vector3d(l.b.x(), l.b.y(), f.a.z() + f.radius);
    leg.thigh_length = (leg.p_BK0 - leg.p_BH).norm();
    leg.shank_length = (leg.p_BA0 - leg.p_BK0).norm();
  }
}

double WalkingPattern::FootAfter(int foot, int steps) const {
  // Step i (0-based) moves foot i % 2 to min((i + 1) * step_length, distance).
  int last = -1;
  for (int i = foot; i < steps; i += 2) last = i;
  return last < 0 ? 0.0 : std::min((last + 1) * command_.step_length, command_.distance);
}

WalkState WalkingPattern::Evaluate(double t) const {
  WalkState state;
  state.t = t;
  const double phase_time = (t - command_.start_time) / command_.step_period;
  int step = static_cast<int>(std::floor(phase_time));
  double phase = phase_time - step;
  if (phase_time < 0.0) {
    step = 0;
    phase = 0.0;
  }
  state.done = num_steps_ == 0 || phase_time >= num_steps_;
  if (state.done) {
    step = num_steps_;
    phase = 0.0;
  }
  state.walking = !state.done && phase_time >= 0.0;
  std::array<double, 2> along{};
  std::array<double, 2> lift{};
  for (int foot = 0; foot < 2; ++foot) {
    const double before = FootAfter(foot, step);
    if (state.walking && step % 2 == foot) {
      const double after = FootAfter(foot, step + 1);
      // Cycloid-like: zero speed at lift-off and touch-down.
      const double s = phase - std::sin(2.0 * std::numbers::pi * phase) / (2.0 * std::numbers::pi);
      along[static_cast<size_t>(foot)] = before + (after - before) * s;
      lift[static_cast<size_t>(foot)] = command_.step_height * std::sin(std::numbers::pi * phase);
    } else {
      along[static_cast<size_t>(foot)] = before;
    }
  }
  // The heel frame follows the feet midpoint, linearly within each step.
  const double mid_before = 0.5 * (FootAfter(0, step) + FootAfter(1, step));
  const double mid_after = state.walking ? 0.5 * (FootAfter(0, step + 1) + FootAfter(1, step + 1)) : mid_before;
  const double heel_along = mid_before + (mid_after - mid_before) * phase;
  const Vector3d forward(std::cos(yaw0_), std::sin(yaw0_), 0.0);
  const Vector3d left(-std::sin(yaw0_), std::cos(yaw0_), 0.0);
  state.heel_x = x0_ + heel_along * forward.x();
  state.heel_y = y0_ + heel_along * forward.y();
  state.heel_yaw = yaw0_;
  for (int foot = 0; foot < 2; ++foot) {
    const double side = legs_[static_cast<size_t>(foot)].p_BH.y();
    state.p_W_foot[static_cast<size_t>(foot)] = Vector3d(x0_, y0_, 0.0) + along[static_cast<size_t>(foot)] * forward +
                                                side * left + Vector3d(0, 0, lift[static_cast<size_t>(foot)]);
  }
  return state;
}

WalkingPattern::LegPoses WalkingPattern::Poses(const WalkState& state) const {
  const Isometry3d X_WB = Eigen::Translation3d(state.heel_x, state.heel_y, 0.0) *
                          Eigen::AngleAxisd(state.heel_yaw, Vector3d::UnitZ());
  const Isometry3d X_BW = X_WB.inverse();
  LegPoses poses;
  for (size_t i = 0; i < 2; ++i) {
    const Leg& leg = legs_[i];
    // The ankle sits above the foot's floor point by its standing height.
    const Vector3d p_BF = X_BW * state.p_W_foot[i];
    const Vector3d p_BA(p_BF.x(), leg.p_BA0.y(), p_BF.z() + leg.p_BA0.z());
    const double dx = p_BA.x() - leg.p_BH.x();
    const double dz = p_BA.z() - leg.p_BH.z();
    const double reach = std::hypot(dx, dz);
    const double l1 = leg.thigh_length, l2 = leg.shank_length;
    const double towards = PitchTowards(dx, dz);
    double thigh_pitch = towards;
    if (reach < l1 + l2 && reach > std::abs(l1 - l2)) {
      // Law of cosines; subtracting the hip angle swings the knee forward (+x).
      const double cos_hip = std::clamp((l1 * l1 + reach * reach - l2 * l2) / (2.0 * l1 * reach), -1.0, 1.0);
      thigh_pitch = towards - std::acos(cos_hip);
    }
    const Vector3d p_BK = leg.p_BH + Pitch(thigh_pitch) * Vector3d(0, 0, -l1);
    const double shank_pitch = PitchTowards(p_BA.x() - p_BK.x(), p_BA.z() - p_BK.z());
    poses[i][0] = RotationAbout(leg.p_BH, Pitch(thigh_pitch), leg.p_BH);
    poses[i][1] = RotationAbout(p_BK, Pitch(shank_pitch), leg.p_BK0);
    poses[i][2] = RotationAbout(p_BA, Eigen::Matrix3d::Identity(), leg.p_BA0);
  }
  return poses;
}

void WalkingPattern::Apply(const WalkState& state, Eigen::Ref<Eigen::VectorXd> q, control::CollisionWorld& world) const {
  q[heel_x_] = state.heel_x;
  q[heel_y_] = state.heel_y;
  q[heel_yaw_] = state.heel_yaw;
  if (!poses_legs_) return;
  // The leg velocities by a forward difference of the pattern itself (a plan, not a
  // measurement): X_BS(t + h) X_BS(t)^-1 is the motion of each segment over h.
  constexpr double kVelocityStep = 1e-3;  // s
  const LegPoses now = Poses(state);
  const LegPoses ahead = Poses(Evaluate(state.t + kVelocityStep));
  for (size_t i = 0; i < 2; ++i) {
    const Leg& leg = legs_[i];
    const std::array<int, 3> segments = {leg.thigh, leg.lower_leg, leg.foot};
    for (size_t k = 0; k < 3; ++k) {
      world.SetSegmentPose(segments[k], now[i][k]);
      const Isometry3d delta = ahead[i][k] * now[i][k].inverse();
      const Eigen::AngleAxisd rotation(delta.linear());
      world.SetSegmentVelocity(segments[k], delta.translation() / kVelocityStep,
                               rotation.axis() * (rotation.angle() / kVelocityStep));
    }
  }
}

}  // namespace pointguard::robot_sim
