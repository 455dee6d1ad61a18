#include "pointguard/robot_sim/control_loop.h"

#include <algorithm>
#include <chrono>
#include <limits>

namespace pointguard::robot_sim {
namespace {

using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

double MinDistance(std::span<const control::Primitive> a, std::span<const control::Primitive> b) {
  double best = kInf;
  for (const control::Primitive& pa : a) {
    for (const control::Primitive& pb : b) best = std::min(best, control::PrimitiveDistance(pa, pb).distance);
  }
  return best;
}

std::optional<WalkingPattern> MakeWalk(const control::RobotModel& model, const std::optional<WalkCommand>& walk,
                                       const Eigen::VectorXd& q0) {
  if (!walk) return std::nullopt;
  const std::array<int, 3> heel = WalkingPattern(model, *walk).heel_joints();  // throws naming a missing joint
  return WalkingPattern(model, *walk, q0[heel[0]], q0[heel[1]], q0[heel[2]]);
}

}  // namespace

ControlLoop::ControlLoop(const control::RobotModel& model, const control::ControllerConfig& config,
                         const Eigen::VectorXd& q0, const ControlLoopOptions& options)
    : model_(model),
      controller_(model, config),
      sim_(model, config.dt),
      walking_(MakeWalk(model, options.walk, q0)),
      measures_(options.measures),
      num_robot_pairs_(model.collision_pairs().size()) {
  sim_.Reset(q0);
  q_stepped_ = sim_.q();
  const auto n = static_cast<Eigen::Index>(model.num_joints());
  hold_ = qdot_prev_ = acc_ = acc_prev_ = jerk_ = Eigen::VectorXd::Zero(n);
  if (measures_.line_of_sight) {
    camera_point_ = model.PointIndex(controller_.config().camera);
    const control::CollisionWorld& world = controller_.world();
    for (int s = 0; s < static_cast<int>(model.segments().size()); ++s) {
      for (const int j : model.avoidance_joints()) {
        if (model.Moves(j, world.segment_link(s))) {
          arm_segments_.push_back(s);
          break;
        }
      }
    }
  }
  for (double* m : {&metrics_.min_distance_m, &metrics_.min_self_distance_m, &metrics_.min_virtual_distance_m,
                    &metrics_.min_gaze_clearance_m, &metrics_.min_object_distance_m}) {
    *m = kInf;
  }
}

void ControlLoop::MeasureHeldObject(control::Hand hand) {
  const int object = controller_.object_segment(hand);
  object_pairs_.clear();
  for (const control::SegmentPair& pair : controller_.world().pairs()) {
    if (pair.a == object || pair.b == object) object_pairs_.push_back(pair);
  }
}

const LoopTick& ControlLoop::Tick(double t_walk_s, bool move) {
  q_stepped_ = sim_.q();
  if (walking_) {
    walking_->Apply(walking_->Evaluate(t_walk_s), q_stepped_, controller_.world());
    for (const int j : walking_->heel_joints()) sim_.SetJoint(j, q_stepped_[j]);
    q_stepped_ = sim_.q();
  }
  const auto start = std::chrono::steady_clock::now();
  const control::StepResult& r = controller_.Step(q_stepped_);
  tick_.step_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start).count();

  ++metrics_.ticks;
  tick_.pair_switched = false;
  if (r.num_evaluated > 0) {
    metrics_.min_distance_m = std::min(metrics_.min_distance_m, r.d);
    if (r.d < 0.0) ++metrics_.penetrations;
    const double d_safe = controller_.config().d_safe;
    const int a = r.closest.segment_a, b = r.closest.segment_b;
    if (r.d < d_safe && prev_a_ >= 0 && (a != prev_a_ || b != prev_b_)) {
      ++metrics_.pair_switches;
      tick_.pair_switched = true;
    }
    prev_a_ = r.d < d_safe ? a : -1;
    prev_b_ = r.d < d_safe ? b : -1;
  }
  if (r.status != control::StepStatus::kOk) ++metrics_.invalid_steps;
  if (!r.qdot.allFinite()) ++metrics_.nan_count;
  MeasureSmoothness(r);
  MeasurePairs();
  if (measures_.line_of_sight) MeasureLineOfSight(r);

  if (move) {
    sim_.Integrate(r.qdot);
  } else {
    sim_.Integrate(hold_);
  }
  if (!sim_.q().allFinite()) ++metrics_.nan_count;
  metrics_.position_clamps = sim_.counters().position_clamps;
  metrics_.velocity_clamps = sim_.counters().velocity_clamps;
  metrics_.joint_limit_violations = metrics_.position_clamps + metrics_.velocity_clamps;
  return tick_;
}

void ControlLoop::MeasureSmoothness(const control::StepResult& r) {
  // Finite differences of the commanded qdot; sim_.tick() is the number of earlier ticks.
  const double dt = sim_.dt();
  acc_ = (r.qdot - qdot_prev_) / dt;
  jerk_ = (acc_ - acc_prev_) / dt;
  tick_.acceleration_peak = sim_.tick() >= 1 ? acc_.cwiseAbs().maxCoeff() : 0.0;
  tick_.jerk_peak = sim_.tick() >= 2 ? jerk_.cwiseAbs().maxCoeff() : 0.0;
  metrics_.peak_joint_acceleration = std::max(metrics_.peak_joint_acceleration, tick_.acceleration_peak);
  metrics_.peak_joint_jerk = std::max(metrics_.peak_joint_jerk, tick_.jerk_peak);
  qdot_prev_ = r.qdot;
  acc_prev_ = acc_;
}

void ControlLoop::MeasurePairs() {
  const control::CollisionWorld& world = controller_.world();
  const double d_a = controller_.config().d_a;
  tick_.self_distance_m = tick_.virtual_distance_m = kInf;
  tick_.self_evaluated = false;
  if (measures_.self_distance) {
    world.Evaluate(world.pairs().first(num_robot_pairs_), d_a, self_report_);
    tick_.self_evaluated = self_report_.num_evaluated > 0;
    if (tick_.self_evaluated) {
      tick_.self_distance_m = self_report_.closest.distance;
      metrics_.min_self_distance_m = std::min(metrics_.min_self_distance_m, tick_.self_distance_m);
      if (tick_.self_distance_m < 0.0) ++metrics_.self_penetrations;
    }
  }
  if (measures_.virtual_distance) {
    world.Evaluate(world.pairs().subspan(num_robot_pairs_), d_a, virtual_report_);
    if (virtual_report_.num_evaluated > 0) {
      tick_.virtual_distance_m = virtual_report_.closest.distance;
      metrics_.min_virtual_distance_m = std::min(metrics_.min_virtual_distance_m, tick_.virtual_distance_m);
    }
  }
  tick_.object_distance_m = kInf;
  for (const control::SegmentPair& pair : object_pairs_) {
    tick_.object_distance_m = std::min(tick_.object_distance_m, world.Distance(pair.a, pair.b).distance);
  }
  metrics_.min_object_distance_m = std::min(metrics_.min_object_distance_m, tick_.object_distance_m);
}

void ControlLoop::MeasureLineOfSight(const control::StepResult& r) {
  // The capsule the controller would place (control::GazeCapsule), also while the controller
  // does not avoid it: how close the arms come to the cameras' view either way.
  const control::CollisionWorld& world = controller_.world();
  const control::ControllerConfig& config = controller_.config();
  const control::GazeCapsuleParameters p{config.gaze_margin, config.gaze_radius, config.grasp_radius};
  const Vector3d p_WC = controller_.kinematics().PointInWorld(model_.points()[static_cast<std::size_t>(camera_point_)]);
  tick_.line_of_sight_m = kInf;
  tick_.line_of_sight_active = false;
  for (const control::Hand hand : control::kHands) {
    const auto h = static_cast<std::size_t>(hand);
    control::Capsule capsule;
    const Vector3d& p_W_target = controller_.target(hand);  // the tag, also behind a pointing goal
    if (!controller_.has_target(hand) || !control::GazeCapsule(p_WC, p_W_target, (r.p_W_hand[h] - p_W_target).norm(), p, capsule)) {
      continue;
    }
    const control::Primitive gaze = control::Primitive::MakeCapsule(capsule);
    tick_.line_of_sight_active = true;
    for (const int s : arm_segments_) {
      tick_.line_of_sight_m = std::min(tick_.line_of_sight_m, MinDistance(world.WorldPrimitives(s), {&gaze, 1}));
    }
  }
  if (tick_.line_of_sight_active) metrics_.min_gaze_clearance_m = std::min(metrics_.min_gaze_clearance_m, tick_.line_of_sight_m);
}

}  // namespace pointguard::robot_sim
