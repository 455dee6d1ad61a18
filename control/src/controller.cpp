#include "pointguard/control/controller.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Scales v so that its norm is at most `limit`.
template <typename V>
void Saturate(V& v, double limit) {
  const double norm = v.norm();
  if (norm > limit) v *= limit / norm;
}

// The double fields of ControllerConfig, by name (README "controller" documents each).
struct NamedField {
  const char* name;
  double ControllerConfig::*field;
};
constexpr NamedField kFields[] = {
    {"dt", &ControllerConfig::dt},
    {"d_a", &ControllerConfig::d_a},
    {"d_b", &ControllerConfig::d_b},
    {"k", &ControllerConfig::k},
    {"task_gain", &ControllerConfig::task_gain},
    {"gaze_gain", &ControllerConfig::gaze_gain},
    {"max_task_speed", &ControllerConfig::max_task_speed},
    {"trajectory_speed", &ControllerConfig::trajectory_speed},
    {"trajectory_acceleration", &ControllerConfig::trajectory_acceleration},
    {"damping_epsilon", &ControllerConfig::damping_epsilon},
    {"max_damping", &ControllerConfig::max_damping},
    {"alpha_jc", &ControllerConfig::alpha_jc},
    {"alpha_ca", &ControllerConfig::alpha_ca},
    {"d_safe", &ControllerConfig::d_safe},
    {"torso_translation_mobility", &ControllerConfig::torso_translation_mobility},
    {"torso_rotation_mobility", &ControllerConfig::torso_rotation_mobility},
    {"head_mobility", &ControllerConfig::head_mobility},
    {"arm_mobility", &ControllerConfig::arm_mobility},
    {"gaze_task_weight", &ControllerConfig::gaze_task_weight},
    {"alpha_t", &ControllerConfig::alpha_t},
    {"avoidance_damping", &ControllerConfig::avoidance_damping},
    {"damper_speed", &ControllerConfig::damper_speed},
    {"damper_stop", &ControllerConfig::damper_stop},
    {"joint_limit_rate", &ControllerConfig::joint_limit_rate},
    {"gaze_margin", &ControllerConfig::gaze_margin},
    {"gaze_radius", &ControllerConfig::gaze_radius},
    {"grasp_radius", &ControllerConfig::grasp_radius},
    {"max_target_range", &ControllerConfig::max_target_range},
};

// The shortest text that reads back as x (0.1, not 0.10000000000000001).
std::string Num(double x) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return error == std::errc() ? std::string(buffer, end) : std::string("?");
}

// An orthonormal pair perpendicular to the unit vector a.
std::pair<Vector3d, Vector3d> Perpendiculars(const Vector3d& a) {
  const Vector3d helper = std::abs(a.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d b2 = a.cross(helper).normalized();  // for a = x: -y ... then b1 = b2 x a
  const Vector3d b1 = b2.cross(a).normalized();
  return {b1, b2};
}

// The point of primitive p's axis (its centre for a sphere) closest to x.
Vector3d ClosestOnAxis(const Primitive& p, const Vector3d& x) { return ClosestPointsOnSegments(p.a, p.b, x, x).c1; }

// Clamps p to the ball of `radius` about `centre`; true when it had to.
bool ClampToBall(const Vector3d& centre, double radius, Vector3d& p) {
  const Vector3d offset = p - centre;
  const double norm = offset.norm();
  if (norm <= radius) return false;
  p = centre + offset * (radius / norm);
  return true;
}

}  // namespace

const char* AvoidanceModeName(AvoidanceMode mode) {
  return mode == AvoidanceMode::kPaper ? "paper" : "multi-pair";
}

bool ParseAvoidanceMode(std::string_view text, AvoidanceMode& mode) {
  if (text == "paper") {
    mode = AvoidanceMode::kPaper;
  } else if (text == "multi-pair") {
    mode = AvoidanceMode::kMultiPair;
  } else {
    return false;
  }
  return true;
}

const char* TargetStatusName(TargetStatus status) {
  switch (status) {
    case TargetStatus::kAccepted: return "accepted";
    case TargetStatus::kClamped: return "clamped";
    case TargetStatus::kRejected: return "rejected";
  }
  return "rejected";
}

const char* StepStatusName(StepStatus status) {
  switch (status) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kInvalidState: return "invalid_state";
    case StepStatus::kNumericalFailure: return "numerical_failure";
  }
  return "numerical_failure";
}

bool ControllerConfig::Set(std::string_view name, double value) {
  if (name == "safety_filter") {
    safety_filter = value != 0.0;
    return true;
  }
  if (name == "contact_goals") {
    contact_goals = value != 0.0;
    return true;
  }
  for (const NamedField& f : kFields) {
    if (name == f.name) {
      this->*f.field = value;
      return true;
    }
  }
  return false;
}

ControllerConfig ControllerConfig::FromModel(const RobotModel& model) {
  ControllerConfig config;
  config.d_a = model.parameters().d_a;
  config.d_b = model.parameters().d_b;
  config.k = model.parameters().k;
  for (const auto& [name, value] : model.parameters().gains) {
    if (!config.Set(name, value)) {
      std::string known = "safety_filter, contact_goals";
      for (const NamedField& f : kFields) known += std::string(", ") + f.name;
      throw ModelError("parameters.gains." + name + ": unknown gain (known: " + known + ")");
    }
  }
  config.Validate();
  return config;
}

void ControllerConfig::Validate() const {
  for (const NamedField& f : kFields) {
    const double v = this->*f.field;
    if (!std::isfinite(v)) throw std::invalid_argument(std::string("controller config: ") + f.name + ": " + Num(v) + " is not finite");
  }
  auto require = [](bool ok, const char* field, double value, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("controller config: ") + field + ": " + Num(value) + " " + what);
  };
  // 10 kHz to 20 Hz: a smaller period makes a run of billions of ticks, a larger one is no
  // longer a velocity controller.
  require(dt >= 1e-4 && dt <= 0.05, "dt", dt, "s is not in [0.0001, 0.05]");
  require(d_b > 0.0, "d_b", d_b, "must be positive");
  require(d_a > d_b, "d_a", d_a, ("must exceed d_b (" + Num(d_b) + ")").c_str());
  require(d_a <= 0.5, "d_a", d_a, "m: a yellow zone wider than 0.5 m would make the whole body one zone");
  require(k > 0.0, "k", k, "must be positive");
  require(task_gain > 0.0, "task_gain", task_gain, "must be positive");
  require(gaze_gain >= 0.0, "gaze_gain", gaze_gain, "must not be negative");
  require(max_task_speed > 0.0, "max_task_speed", max_task_speed, "must be positive");
  require(trajectory_speed > 0.0, "trajectory_speed", trajectory_speed, "must be positive");
  require(trajectory_acceleration > 0.0, "trajectory_acceleration", trajectory_acceleration, "must be positive");
  require(damping_epsilon > 0.0, "damping_epsilon", damping_epsilon, "must be positive");
  require(max_damping > 0.0, "max_damping", max_damping, "must be positive");
  require(alpha_jc >= 0.0, "alpha_jc", alpha_jc, "must not be negative");
  require(alpha_ca >= 0.0, "alpha_ca", alpha_ca, "must not be negative");
  require(d_safe >= d_a, "d_safe", d_safe, ("must be at least d_a (" + Num(d_a) + ")").c_str());
  require(torso_translation_mobility >= 0.0, "torso_translation_mobility", torso_translation_mobility, "must not be negative");
  require(torso_rotation_mobility >= 0.0, "torso_rotation_mobility", torso_rotation_mobility, "must not be negative");
  require(head_mobility >= 0.0, "head_mobility", head_mobility, "must not be negative");
  require(arm_mobility > 0.0, "arm_mobility", arm_mobility, "must be positive");
  require(gaze_task_weight >= 0.0, "gaze_task_weight", gaze_task_weight, "must not be negative");
  require(alpha_t >= 0.0, "alpha_t", alpha_t, "must not be negative");
  require(avoidance_damping > 0.0, "avoidance_damping", avoidance_damping, "must be positive");
  require(damper_speed > 0.0, "damper_speed", damper_speed, "must be positive");
  require(damper_stop >= 0.0 && damper_stop < d_b, "damper_stop", damper_stop, "must be in [0, d_b)");
  require(joint_limit_rate > 0.0 && joint_limit_rate <= 1.0, "joint_limit_rate", joint_limit_rate, "must be in (0, 1]");
  require(gaze_margin >= 0.0, "gaze_margin", gaze_margin, "must not be negative");
  require(gaze_radius > 0.0, "gaze_radius", gaze_radius, "must be positive");
  require(grasp_radius >= 0.0, "grasp_radius", grasp_radius, "must not be negative");
  require(max_target_range > 0.0, "max_target_range", max_target_range, "must be positive");
  if (!optical_axis_L.allFinite() || optical_axis_L.norm() < 1e-9) {
    throw std::invalid_argument("controller config: optical_axis_L must be a finite non-zero vector");
  }
}

Controller::Controller(const RobotModel& model, const ControllerConfig& config)
    : model_(model),
      config_(config),
      n_(model.num_joints()),
      kinematics_(model),
      world_(model),
      report_(64),
      trajectory_{TargetTrajectory(config.trajectory_speed, config.trajectory_acceleration),
                  TargetTrajectory(config.trajectory_speed, config.trajectory_acceleration)} {
  config_.Validate();
  if (n_ > kMaxJoints) {
    throw ModelError("model '" + model.name() + "': " + std::to_string(n_) + " joints; the controller takes at most " +
                     std::to_string(kMaxJoints));
  }
  tip_point_[Index(Hand::kRight)] = model.PointIndex(config_.right_tip);
  tip_point_[Index(Hand::kLeft)] = model.PointIndex(config_.left_tip);
  camera_point_ = model.PointIndex(config_.camera);
  const Vector3d axis_L = config_.optical_axis_L.normalized();
  config_.optical_axis_L = axis_L;
  std::tie(gaze_b1_L_, gaze_b2_L_) = Perpendiculars(axis_L);

  controlled_ = JointVector::Zero(n_);
  avoidance_ = JointVector::Zero(n_);
  base_mobility_ = JointVector::Zero(n_);
  q_centre_ = model.centre_configuration();
  for (int j = 0; j < n_; ++j) {
    const Joint& joint = model.joint(j);
    if (joint.group == "heel") continue;  // walking moves these, never the controller
    controlled_[j] = 1.0;
    avoidance_[j] = joint.avoidance ? 1.0 : 0.0;
    if (joint.group == "torso") {
      base_mobility_[j] = joint.type == JointType::kPrismatic ? config_.torso_translation_mobility
                                                              : config_.torso_rotation_mobility;
    } else if (joint.group == "head") {
      base_mobility_[j] = config_.head_mobility;
    } else {
      base_mobility_[j] = config_.arm_mobility;
    }
  }
  if (avoidance_.sum() == 0.0) throw ModelError("model '" + model.name() + "': no joint is marked avoidance");
  mobility_ = base_mobility_;
  avoid_mobility_ = mobility_.cwiseProduct(avoidance_);

  // Contact goals: each hand's segments and the torso segments its pairs reach.
  for (const Hand hand : kHands) {
    ContactSet& set = contact_set_[Index(hand)];
    const int hand_link = model.points()[static_cast<size_t>(tip_point_[Index(hand)])].link;
    const int forearm_link = hand_link == kWorld ? kWorld : model.joint(hand_link).parent;
    int hand_segment = -1;
    for (int s = 0; s < world_.num_segments(); ++s) {
      if (world_.segment_link(s) == hand_link && set.limb[0] < 0) set.limb[0] = hand_segment = s;
      if (world_.segment_link(s) == forearm_link && forearm_link != kWorld && set.limb[1] < 0) set.limb[1] = s;
    }
    for (const SegmentPair& pair : world_.pairs()) {
      if (hand_segment < 0 || (pair.a != hand_segment && pair.b != hand_segment)) continue;
      const int other = pair.a == hand_segment ? pair.b : pair.a;
      if (world_.segment_link(other) != model.upper_body_link() || set.num_torso == kMaxContactSegments) continue;
      set.torso[static_cast<size_t>(set.num_torso++)] = other;
    }
  }

  // Virtual segments, reserved now so that run time only toggles and moves them.
  const Primitive placeholder = Primitive::MakeCapsule({Vector3d::Zero(), Vector3d::UnitX() * 0.01, 0.01});
  const int num_robot_segments = world_.num_segments();
  for (const Hand hand : kHands) {
    const int link = model.points()[static_cast<size_t>(tip_point_[Index(hand)])].link;
    const int forearm_link = link == kWorld ? kWorld : model.joint(link).parent;
    const int s = world_.AddSegment(std::string(HandName(hand)) + "_object", link, {&placeholder, 1}, false);
    object_segment_[Index(hand)] = s;
    // A held object may hit every segment but the hand holding it and that hand's forearm.
    for (int other = 0; other < num_robot_segments; ++other) {
      const int other_link = world_.segment_link(other);
      if (other_link != link && other_link != forearm_link) world_.AddPair(s, other);
    }
  }
  for (const Hand hand : kHands) {
    const int s = world_.AddSegment(std::string("gaze_") + HandName(hand), kWorld, {&placeholder, 1}, false);
    gaze_segment_[Index(hand)] = s;
    // The line of sight must stay clear of every arm segment (the ones avoidance joints move).
    for (int other = 0; other < num_robot_segments; ++other) {
      const int other_link = world_.segment_link(other);
      bool arm = false;
      for (const int j : model.avoidance_joints()) arm = arm || model.Moves(j, other_link);
      if (arm) world_.AddPair(other, s);  // the arm first: p_1 of Eq. 2 on the moving limb
    }
  }
  yellow_.resize(static_cast<size_t>(report_.capacity()));
  for (auto& g : goal_) g.setZero();
  for (auto& p : p_B_hold_) p.setZero();
  result_.qdot = Eigen::VectorXd::Zero(n_);
  for (const Hand hand : kHands) {
    result_.p_W_hand[Index(hand)].setZero();
    result_.p_W_reference[Index(hand)].setZero();
    result_.p_W_target[Index(hand)].setZero();
    result_.p_W_contact[Index(hand)].setZero();
    result_.p_W_hand_surface[Index(hand)].setZero();
  }
  q_ = JointVector::Zero(n_);
  J_task_ = RowsJacobian<kTaskRows>::Zero(kTaskRows, n_);
  J_point_.resize(3, n_);
  J_omega_.resize(3, n_);
  xi_ = qdot_wbm_ = qdot_ca_ = qdot_blend_ = qdot_out_ = tmp_ = lo_ = hi_ = JointVector::Zero(n_);
}

TargetStatus Controller::SetTarget(Hand hand, const Vector3d& p_WT) {
  if (!p_WT.allFinite()) return TargetStatus::kRejected;
  Vector3d p = p_WT;
  const bool clamped = ClampToBall(kinematics_.X_WB().translation(), config_.max_target_range, p);
  goal_[Index(hand)] = p;
  has_goal_[Index(hand)] = true;
  goal_pending_[Index(hand)] = true;
  return clamped ? TargetStatus::kClamped : TargetStatus::kAccepted;
}

TargetStatus Controller::SetGazePoint(const Vector3d& p_W) {
  if (!p_W.allFinite()) return TargetStatus::kRejected;
  gaze_point_ = p_W;
  has_gaze_point_ = true;
  const bool clamped = ClampToBall(kinematics_.X_WB().translation(), config_.max_target_range, gaze_point_);
  return clamped ? TargetStatus::kClamped : TargetStatus::kAccepted;
}

bool Controller::AttachObject(Hand hand, const Capsule& object_L) {
  DetachObject();
  if (!object_L.a.allFinite() || !object_L.b.allFinite() || !(object_L.radius > 0.0) ||
      !std::isfinite(object_L.radius)) {
    return false;
  }
  const int s = object_segment_[Index(hand)];
  world_.SetPrimitive(s, 0, Primitive::MakeCapsule(object_L));
  world_.SetEnabled(s, true);
  attached_object_ = s;
  return true;
}

void Controller::DetachObject() {
  if (attached_object_ >= 0) world_.SetEnabled(attached_object_, false);
  attached_object_ = -1;
}

void Controller::Reset() {
  for (const Hand hand : kHands) {
    started_[Index(hand)] = false;
    has_goal_[Index(hand)] = false;
    goal_pending_[Index(hand)] = false;
  }
}

const StepResult& Controller::Step(const Eigen::Ref<const Eigen::VectorXd>& q) {
  StepResult& r = result_;
  r.status = StepStatus::kOk;
  r.filter = SafetyFilterResult{};
  if (q.size() != n_ || !q.allFinite()) {
    r.status = StepStatus::kInvalidState;
    r.qdot.setZero();
    return r;
  }
  q_ = q;
  ForwardKinematics(model_, q, kinematics_);

  // Targets: a pending goal starts its line from where the hand is now.
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const Vector3d p_hand = kinematics_.PointInWorld(model_.points()[static_cast<size_t>(tip_point_[h])]);
    r.p_W_hand[h] = p_hand;
    if (!started_[h]) p_B_hold_[h] = kinematics_.X_BW() * p_hand;
    started_[h] = true;
    if (!has_goal_[h]) {
      goal_[h] = kinematics_.X_WB() * p_B_hold_[h];
      trajectory_[h].Hold(goal_[h]);
    }
    if (goal_pending_[h]) {
      trajectory_[h].Start(p_hand, goal_[h]);
      goal_pending_[h] = false;
    }
    trajectory_[h].Advance(config_.dt);
    r.p_W_reference[h] = trajectory_[h].position();
    r.p_W_target[h] = goal_[h];
    r.error_m[h] = (p_hand - goal_[h]).norm();
  }

  UpdateGazeCapsules();
  world_.UpdatePoses(kinematics_);
  world_.Evaluate(config_.d_safe, report_);
  UpdateContactGoals();

  // The closest pair and the blend (Eq. 1, 3, 14).
  r.num_evaluated = report_.num_evaluated;
  r.closest = report_.closest;
  r.d = report_.num_evaluated > 0 ? report_.closest.distance : kInf;
  r.closest_a = r.num_evaluated > 0 ? std::string_view(world_.segment_name(r.closest.segment_a)) : std::string_view();
  r.closest_b = r.num_evaluated > 0 ? std::string_view(world_.segment_name(r.closest.segment_b)) : std::string_view();
  r.f = BlendingCoefficient(r.d, config_.d_a, config_.d_b);
  r.zone = ZoneOf(r.d, config_.d_a, config_.d_b);
  r.force = VirtualForce(r.d, config_.d_a, config_.k);
  if (r.contact[0] || r.contact[1]) {
    // A contact pair blends over [d_s, rest] (it may come closer than d_a: the goal is there).
    // Paper mode: the closest pair's f; multi-pair: the largest of every pair's own f(d_i),
    // which for the others is Eq. 14's.
    r.f = r.num_evaluated > 0 ? PairBlend(r.closest) : 0.0;
    if (config_.mode == AvoidanceMode::kMultiPair) {
      for (const SegmentDistance& pair : report_.near()) r.f = std::max(r.f, PairBlend(pair));
    }
    r.force = VirtualForce(r.d, RestDistance(r.closest), config_.k);
  }
  num_yellow_ = 0;
  for (const SegmentDistance& pair : report_.near()) {
    if (pair.distance <= config_.d_a) yellow_[static_cast<size_t>(num_yellow_++)] = pair;
  }
  // Closest first, so that the avoidance rows keep the most urgent pairs when capped.
  std::sort(yellow_.begin(), yellow_.begin() + num_yellow_,
            [](const SegmentDistance& x, const SegmentDistance& y) { return x.distance < y.distance; });
  r.yellow_pairs = {yellow_.data(), static_cast<size_t>(num_yellow_)};

  UpdateMobility();
  BuildTasks();
  FillAvoidRows();
  WholeBodyMotion();
  ScaleToVelocityLimits(qdot_wbm_);
  if (r.f > 0.0) {
    CollisionAvoidance();
    ScaleToVelocityLimits(qdot_ca_);
    qdot_blend_ = r.f * qdot_ca_ + (1.0 - r.f) * qdot_wbm_;
  } else {
    r.num_avoid_rows = 0;
    qdot_blend_ = qdot_wbm_;
  }
  Filter();

  if (!qdot_out_.allFinite()) {
    r.status = StepStatus::kNumericalFailure;
    qdot_out_.setZero();
  }
  r.qdot = qdot_out_;
  return r;
}

void Controller::ScaleToVelocityLimits(JointVector& qdot) const {
  // Scaling the whole vector keeps the direction of motion (the task's path), where clamping
  // each joint would bend it, and near a singularity makes the joints chatter between their
  // limits from one tick to the next.
  double scale = 1.0;
  for (int j = 0; j < n_; ++j) {
    const double v = std::abs(qdot[j]);
    if (v > model_.velocity_limits()[j]) scale = std::min(scale, model_.velocity_limits()[j] / v);
  }
  qdot *= scale;
}

void Controller::UpdateMobility() {
  // Weighted least-norm (Chan & Dubey 1995): W_j = 1 + |dH/dq_j| with the limit potential
  // H = sum (u - l)^2 / (4 (u - q)(q - l)), which is 1 at the centre and grows without bound at
  // a limit. A joint approaching its limit stops taking part in the task (its mobility tends to
  // 0) instead of being clamped afterwards, which would bend the task motion; xi_jc then
  // brings it back through the nullspace.
  for (int j = 0; j < n_; ++j) {
    if (base_mobility_[j] == 0.0) {
      mobility_[j] = 0.0;
      continue;
    }
    const double l = model_.lower_limits()[j], u = model_.upper_limits()[j];
    const double to_upper = std::max(u - q_[j], 1e-9), to_lower = std::max(q_[j] - l, 1e-9);
    const double gradient = (u - l) * (u - l) * (2.0 * q_[j] - u - l) / (4.0 * to_upper * to_upper * to_lower * to_lower);
    mobility_[j] = base_mobility_[j] / (1.0 + std::abs(gradient));
  }
  avoid_mobility_ = mobility_.cwiseProduct(avoidance_);
}

bool Controller::SetGazeCapsuleOriginInB(const Vector3d& p_B) {
  if (!p_B.allFinite()) return false;
  p_B_gaze_origin_ = p_B;
  has_fixed_gaze_origin_ = true;
  return true;
}

void Controller::UpdateGazeCapsules() {
  const Vector3d p_WC = has_fixed_gaze_origin_
                            ? Vector3d(kinematics_.X_WB() * p_B_gaze_origin_)
                            : kinematics_.PointInWorld(model_.points()[static_cast<size_t>(camera_point_)]);
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const int s = gaze_segment_[h];
    bool on = gaze_capsules_enabled_ && has_goal_[h] && result_.error_m[h] > config_.grasp_radius;
    const Vector3d line = goal_[h] - p_WC;
    const double length = line.norm();
    if (length <= config_.gaze_margin + 1e-3) on = false;
    if (on) {
      const Vector3d end = goal_[h] - line * (config_.gaze_margin / length);
      world_.SetPrimitive(s, 0, Primitive::MakeCapsule({p_WC, end, config_.gaze_radius}));
    }
    world_.SetEnabled(s, on);
    result_.gaze_capsule_on[h] = on;
  }
}

void Controller::BuildTasks() {
  StepResult& r = result_;
  const auto mask = controlled_.asDiagonal();
  // Hands: position tasks on the trajectory reference, with saturated feedback.
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const BodyPoint& tip = model_.points()[static_cast<size_t>(tip_point_[h])];
    const int row = 3 * static_cast<int>(h);
    if (r.contact[h]) {
      // The hand's surface point closest to the contact point reaches for it: with the tip the
      // rigid forearm-hand rod would touch with its wrist end first and stop short.
      PointJacobian(model_, kinematics_, tip.link, r.p_W_hand_surface[h], J_point_);
      J_task_.middleRows<3>(row).noalias() = J_point_ * mask;
      Vector3d feedback = config_.task_gain * (r.p_W_contact[h] - r.p_W_hand_surface[h]);
      Saturate(feedback, config_.max_task_speed);
      e_task_.segment<3>(row) = feedback / config_.task_gain;
      rdot_task_.segment<3>(row) = feedback;
      continue;
    }
    PointJacobian(model_, kinematics_, tip.link, r.p_W_hand[h], J_point_);
    J_task_.middleRows<3>(row).noalias() = J_point_ * mask;
    const Vector3d e = trajectory_[h].position() - r.p_W_hand[h];
    Vector3d feedback = config_.task_gain * e;
    Saturate(feedback, config_.max_task_speed);
    e_task_.segment<3>(row) = feedback / config_.task_gain;
    rdot_task_.segment<3>(row) = trajectory_[h].velocity() + feedback;
  }
  // Gaze: turn the optical axis a towards u, the unit direction to the gaze point. The error
  // c = a x u is the rotation that aligns them; its components on b1, b2 (perpendicular to a)
  // are the 2-DOF task. The line of sight also turns when the camera translates, hence the
  // u x J_C / rho term: d(c)/dt ~ (omega + u x v_C / rho) projected on b1, b2.
  const BodyPoint& camera = model_.points()[static_cast<size_t>(camera_point_)];
  const Vector3d p_WC = kinematics_.PointInWorld(camera);
  r.p_W_gaze = has_gaze_point_ ? gaze_point_ : Vector3d(0.5 * (goal_[0] + goal_[1]));
  const Eigen::Matrix3d R_WL = kinematics_.X_WL(camera.link).linear();
  const Vector3d a = R_WL * config_.optical_axis_L;
  const Vector3d b1 = R_WL * gaze_b1_L_;
  const Vector3d b2 = R_WL * gaze_b2_L_;
  const Vector3d line = r.p_W_gaze - p_WC;
  const double rho = line.norm();
  if (rho < 0.05) {  // the gaze point is at the camera: no direction to aim at
    J_task_.middleRows<2>(6).setZero();
    e_task_.segment<2>(6).setZero();
    rdot_task_.segment<2>(6).setZero();
    r.gaze_error_rad = 0.0;
    return;
  }
  const Vector3d u = line / rho;
  Vector3d c = a.cross(u);
  if (a.dot(u) < 0.0) c = c.norm() > 1e-9 ? Vector3d(c.normalized()) : b1;  // more than 90 deg off
  r.gaze_error_rad = std::atan2(a.cross(u).norm(), a.dot(u));
  J_omega_.setZero();
  for (const int j : model_.support(camera.link)) {
    if (model_.joint(j).type == JointType::kRevolute) J_omega_.col(j) = kinematics_.axis_W(j);
  }
  PointJacobian(model_, kinematics_, camera.link, p_WC, J_point_);
  for (int j = 0; j < n_; ++j) J_omega_.col(j) += u.cross(J_point_.col(j)) / rho;
  J_task_.row(6).noalias() = b1.transpose() * J_omega_ * mask;
  J_task_.row(7).noalias() = b2.transpose() * J_omega_ * mask;
  Eigen::Vector2d e_gaze(b1.dot(c), b2.dot(c));
  e_task_.segment<2>(6) = e_gaze;
  Eigen::Vector2d gaze_rate = config_.gaze_gain * e_gaze;
  Saturate(gaze_rate, 2.0);  // rad/s: about the head joints' speed limit
  rdot_task_.segment<2>(6) = gaze_rate;
}

void Controller::FillAvoidRows() {
  num_rows_ = std::min(num_yellow_, kMaxAvoidRows);
  J_avoid_.resize(num_rows_, n_);
  J_force_.resize(num_rows_, n_);
  avoid_distance_.resize(num_rows_);
  avoid_drift_.resize(num_rows_);
  for (int i = 0; i < num_rows_; ++i) {
    const SegmentDistance& pair = yellow_[static_cast<size_t>(i)];
    RelativeNormalJacobian(model_, kinematics_, pair.link_a, pair.p_WA, pair.link_b, pair.p_WB, pair.nhat_BA_W,
                           model_.all_joints(), J_avoid_.row(i));
    J_avoid_.row(i) = J_avoid_.row(i).cwiseProduct(controlled_.transpose());
    J_force_.row(i) = J_avoid_.row(i).cwiseProduct(avoidance_.transpose());
    avoid_distance_[i] = pair.distance;
    // d-dot = J_y qdot + n . (v_A - v_B), the second term from segments that move within their
    // links (the walking legs): the avoidance and the dampers must see it, or a swinging thigh
    // walks into a hand that q holds still.
    avoid_drift_[i] = pair.nhat_BA_W.dot(world_.SegmentPointVelocity(pair.segment_a, pair.p_WA) -
                                         world_.SegmentPointVelocity(pair.segment_b, pair.p_WB));
  }
}

void Controller::WholeBodyMotion() {
  StepResult& r = result_;
  task_inverse_.Compute(J_task_, mobility_, config_.damping_epsilon, config_.max_damping);
  r.damped_directions = task_inverse_.num_damped();
  // xi_jc (Eq. 11-12, W_jc = I): each joint drifts to its centre with time constant 1/alpha_jc.
  xi_ = -config_.alpha_jc * (q_ - q_centre_).cwiseProduct(controlled_);
  // xi_ca (Eq. 13), signed to increase d: alpha_ca J_y# (d_safe - d) on the avoidance joints,
  // for the closest pair (paper) or for every pair closer than d_safe (multi-pair).
  auto add_collision_gradient = [&](const SegmentDistance& pair) {
    if (!(pair.distance < config_.d_safe)) return;
    Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxJoints> J_y(1, n_);
    RelativeNormalJacobian(model_, kinematics_, pair.link_a, pair.p_WA, pair.link_b, pair.p_WB, pair.nhat_BA_W,
                           model_.all_joints(), J_y.row(0));
    J_y = J_y.cwiseProduct(avoidance_.transpose());
    const double mu2 = config_.avoidance_damping * config_.avoidance_damping;
    const double JWJ = J_y.cwiseProduct(J_y).dot(avoid_mobility_.transpose());
    xi_ += (config_.alpha_ca * (config_.d_safe - pair.distance) / (JWJ + mu2)) *
           avoid_mobility_.cwiseProduct(J_y.transpose());
  };
  if (config_.mode == AvoidanceMode::kPaper) {
    if (report_.num_evaluated > 0) add_collision_gradient(report_.closest);
  } else {
    for (const SegmentDistance& pair : report_.near()) add_collision_gradient(pair);
  }
  // Eq. 8-9 without forming N: J# rdot + (I - J# J) xi = J# (rdot - J xi) + xi.
  const Eigen::Matrix<double, kTaskRows, 1> y = rdot_task_ - J_task_ * xi_;
  task_inverse_.Apply(y, qdot_wbm_);
  qdot_wbm_ += xi_;
}

void Controller::CollisionAvoidance() {
  StepResult& r = result_;
  // Rows: the closest pair (paper) or every yellow pair weighted by its own f(d_i), so that a
  // pair entering at d_a (f = 0) fades in instead of switching the projector (multi-pair).
  const int rows = config_.mode == AvoidanceMode::kPaper ? std::min(num_rows_, 1) : num_rows_;
  r.num_avoid_rows = rows;
  if (rows == 0) {
    qdot_ca_.setZero();
    return;
  }
  // The rows are the first `rows` of J_avoid_ (sorted closest first).
  AvoidJacobian J = J_avoid_.topRows(rows);
  AvoidJacobian J_f = J_force_.topRows(rows);
  avoid_weight_.resize(rows);
  avoid_force_.resize(rows);
  for (int i = 0; i < rows; ++i) {
    const double d = avoid_distance_[i];
    const SegmentDistance& pair = yellow_[static_cast<size_t>(i)];
    avoid_weight_[i] = config_.mode == AvoidanceMode::kPaper ? 1.0 : BlendingCoefficient(d, config_.d_a, config_.d_b);
    // The separation speed F = k (rest - d) asks of q (rest = d_a but for a contact pair),
    // plus what an approaching leg takes away (a receding one is not followed).
    avoid_force_[i] = VirtualForce(d, RestDistance(pair), config_.k) + std::max(0.0, -avoid_drift_[i]);
  }
  // Eq. 2: J_y# F on the avoidance joints (3 shoulder + elbow per arm, paper Sec. IV-A).
  force_inverse_.Compute(J_f, avoidance_, avoid_weight_, config_.avoidance_damping);
  force_inverse_.Apply(avoid_force_, qdot_ca_);
  // Eq. 5-7: xi_t = -alpha_t W^-1 J^T W_t (r - r_t), with the saturated task error: the
  // gradient in the same joint metric as the whole-body motion, so that the torso is not
  // driven into its limits by its large prismatic columns.
  Eigen::Matrix<double, kTaskRows, 1> weighted = e_task_;
  weighted.segment<2>(6) *= config_.gaze_task_weight;
  tmp_.noalias() = config_.alpha_t * mobility_.cwiseProduct(J_task_.transpose() * weighted);
  // Eq. 4: N_ca xi_t. The projector uses the rows over every controlled joint, so that the
  // target motion changes no avoided distance to first order, whichever joint it uses.
  avoid_inverse_.Compute(J, mobility_, avoid_weight_, config_.avoidance_damping);
  AvoidVector Jxi = J * tmp_;
  JointVector correction(n_);
  avoid_inverse_.Apply(Jxi, correction);
  qdot_ca_ += tmp_ - correction;
}

double Controller::RestDistance(const SegmentDistance& pair) const {
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    if (!result_.contact[h]) continue;
    const ContactSet& set = contact_set_[h];
    for (const int limb : set.limb) {
      if (limb < 0 || (pair.segment_a != limb && pair.segment_b != limb)) continue;
      const int other = pair.segment_a == limb ? pair.segment_b : pair.segment_a;
      for (int k = 0; k < set.num_torso; ++k) {
        if (set.torso[static_cast<size_t>(k)] == other) return contact_rest_[h];
      }
    }
  }
  return config_.d_a;
}

double Controller::PairBlend(const SegmentDistance& pair) const {
  const double rest = RestDistance(pair);
  return rest < config_.d_a ? BlendingCoefficient(pair.distance, rest, config_.damper_stop)
                            : BlendingCoefficient(pair.distance, config_.d_a, config_.d_b);
}

void Controller::UpdateContactGoals() {
  // A goal within d_a of the torso cannot be reached by the tip under Eq. 1-3: F pushes the
  // arm back out to d_a, and a goal inside the torso pins the hand where the blend balances
  // the pull (about 19 mm away). Such a goal becomes a contact: C is the goal, or for a goal
  // closer than d_b the closest point of the torso inflated by d_b (clear of its other
  // primitives); the hand's surface reaches for C, and the hand's and forearm's pairs with the
  // torso rest at C's clearance instead of d_a. The dampers still hold every pair beyond d_s.
  // It engages when the reference has come within grasp_radius of the goal (the line to the
  // goal is followed first; a goal re-set every tick, as the closed loop does, restarts the line
  // from the hand, so arrival alone would never come) and stays on, with 5 mm of hysteresis
  // against toggling as the trunk moves, until the goal leaves the torso's yellow zone.
  constexpr double kHysteresis = 0.005;  // m
  StepResult& r = result_;
  const Vector3d forward_W = kinematics_.X_WL(model_.upper_body_link()).linear().col(0);
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const ContactSet& set = contact_set_[h];
    const bool was_contact = r.contact[h];
    r.contact[h] = false;
    r.p_W_contact[h].setZero();
    r.p_W_hand_surface[h].setZero();
    if (!config_.contact_goals || !has_goal_[h] || set.limb[0] < 0) continue;
    const bool near_goal = (trajectory_[h].position() - goal_[h]).norm() <= config_.grasp_radius;
    if (!was_contact && !near_goal) continue;
    const Vector3d& T = goal_[h];
    double clearance = kInf;
    for (int k = 0; k < set.num_torso; ++k) {
      for (const Primitive& p : world_.WorldPrimitives(set.torso[static_cast<size_t>(k)])) {
        clearance = std::min(clearance, (T - ClosestOnAxis(p, T)).norm() - p.radius);
      }
    }
    if (!(clearance < config_.d_a + (was_contact ? kHysteresis : 0.0))) continue;
    Vector3d C = T;
    if (clearance < config_.d_b) {
      double best = kInf;
      for (int k = 0; k < set.num_torso; ++k) {
        for (const Primitive& p : world_.WorldPrimitives(set.torso[static_cast<size_t>(k)])) {
          const Vector3d c = ClosestOnAxis(p, T);
          const Vector3d out = (T - c).norm() > 1e-9 ? Vector3d((T - c).normalized()) : forward_W;
          Vector3d candidate = c + out * (p.radius + config_.d_b);
          // In a crease between primitives the projection onto one lands inside another: push
          // it out of each in turn (a few passes converge on the union's inflated surface).
          bool clear = false;
          for (int pass = 0; pass < 4 && !clear; ++pass) {
            clear = true;
            for (int m = 0; m < set.num_torso; ++m) {
              for (const Primitive& q : world_.WorldPrimitives(set.torso[static_cast<size_t>(m)])) {
                const Vector3d cq = ClosestOnAxis(q, candidate);
                const double reach = q.radius + config_.d_b;
                if ((candidate - cq).norm() >= reach - 1e-9) continue;
                clear = false;
                const Vector3d away = (candidate - cq).norm() > 1e-9 ? Vector3d((candidate - cq).normalized()) : out;
                candidate = cq + away * reach;
              }
            }
          }
          if (clear && (candidate - T).norm() < best) {
            best = (candidate - T).norm();
            C = candidate;
          }
        }
      }
      if (!(best < kInf)) continue;  // no clear point (a degenerate torso): reach with the tip
    }
    // The hand's surface point closest to C.
    double best = kInf;
    for (const Primitive& p : world_.WorldPrimitives(set.limb[0])) {
      const Vector3d axis = ClosestOnAxis(p, C);
      const Vector3d to_C = C - axis;
      const double gap = to_C.norm() - p.radius;
      if (gap < best) {
        best = gap;
        r.p_W_hand_surface[h] = to_C.norm() > 1e-9 ? Vector3d(axis + to_C * (p.radius / to_C.norm())) : axis;
      }
    }
    r.p_W_contact[h] = C;
    contact_rest_[h] = std::max(config_.d_b, clearance);
    r.contact[h] = true;
  }
}

void Controller::Filter() {
  StepResult& r = result_;
  const double beta_dt = config_.joint_limit_rate / config_.dt;
  for (int j = 0; j < n_; ++j) {
    if (controlled_[j] == 0.0) {
      lo_[j] = hi_[j] = 0.0;
      continue;
    }
    const double v = model_.velocity_limits()[j];
    lo_[j] = std::max(-v, beta_dt * (model_.lower_limits()[j] - q_[j]));
    hi_[j] = std::min(v, beta_dt * (model_.upper_limits()[j] - q_[j]));
    if (lo_[j] > hi_[j]) hi_[j] = lo_[j];  // outside a limit: move back at full speed
  }
  if (!config_.safety_filter) {
    qdot_out_ = qdot_blend_.cwiseMax(lo_).cwiseMin(hi_);
    r.filter.correction = (qdot_out_ - qdot_blend_).norm();
    r.filter.active = r.filter.correction > 0.0;
    return;
  }
  // Velocity dampers on every yellow pair: J_y qdot + drift >= -xi (d - d_s) / (d_a - d_s).
  G_ = J_avoid_;
  h_.resize(num_rows_);
  const double span = config_.d_a - config_.damper_stop;
  for (int i = 0; i < num_rows_; ++i) {
    h_[i] = -config_.damper_speed * (avoid_distance_[i] - config_.damper_stop) / span - avoid_drift_[i];
  }
  r.filter = FilterVelocity(qdot_blend_, mobility_, lo_, hi_, G_, h_, qdot_out_);
}

}  // namespace pointguard::control
