#include "pointguard/control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "pointguard/control/joint_centre_gradient.h"
#include "pointguard/control/target_gradient.h"
#include "pointguard/control/whole_body_velocity.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The virtual segments (a held object and a gaze capsule per hand) each pair with at most every
// segment of the robot, so the world and its report are sized from the model, once.
constexpr int kVirtualSegments = 2 * kNumHands;
int VirtualPairCapacity(const RobotModel& model) {
  return kVirtualSegments * static_cast<int>(model.segments().size());
}
int PairCapacity(const RobotModel& model) {
  return static_cast<int>(model.collision_pairs().size()) + VirtualPairCapacity(model);
}

// An orthonormal pair perpendicular to the unit vector a.
std::pair<Vector3d, Vector3d> Perpendiculars(const Vector3d& a) {
  const Vector3d helper = std::abs(a.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d b2 = a.cross(helper).normalized();
  const Vector3d b1 = b2.cross(a).normalized();
  return {b1, b2};
}

// Clamps p to the ball of `radius` about `centre`; true when it had to.
bool ClampToBall(const Vector3d& centre, double radius, Vector3d& p) {
  const Vector3d offset = p - centre;
  const double norm = offset.norm();
  if (norm <= radius) return false;
  p = centre + offset * (radius / norm);
  return true;
}

}  // namespace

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

Controller::Controller(const RobotModel& model, const ControllerConfig& config)
    : model_(model),
      config_(config),
      n_(model.num_joints()),
      kinematics_(model),
      world_(model, kVirtualSegments, kVirtualSegments, VirtualPairCapacity(model)),
      report_(PairCapacity(model)),
      contacts_(world_, {}, {}),
      virtual_(),
      trajectory_{TargetTrajectory(config.trajectory_speed, config.trajectory_acceleration),
                  TargetTrajectory(config.trajectory_speed, config.trajectory_acceleration)},
      posture_search_(model, GoalPostureOptions{.clearance_m = config.d_b, .path_clearance_m = config.d_a}),
      path_kinematics_(model) {
  config_.Validate();
  if (n_ > kMaxJoints) {
    throw ModelError("model '" + model.name() + "': " + std::to_string(n_) + " joints; the controller takes at most " +
                     std::to_string(kMaxJoints));
  }
  if (model.end_effectors().size() != static_cast<size_t>(kNumHands)) {
    throw ModelError("model '" + model.name() + "': the controller points with " + std::to_string(kNumHands) +
                     " end-effectors (right, left); the model declares " + std::to_string(model.end_effectors().size()));
  }
  for (const Hand hand : kHands) {
    const EndEffector& end_effector = model.end_effectors()[Index(hand)];
    tip_point_[Index(hand)] = end_effector.tip_point;
    arm_[Index(hand)] = ArmOf(model, end_effector);
    // The hand's thickness, which a pointing goal keeps clear of the gaze capsules.
    if (!end_effector.limb_segments.empty()) {
      for (const Primitive& primitive : model.segments()[static_cast<size_t>(end_effector.limb_segments[0])].primitives) {
        hand_radius_[Index(hand)] = std::max(hand_radius_[Index(hand)], primitive.radius);
      }
    }
  }
  camera_point_ = model.camera().point;
  gaze_task_ = camera_point_ >= 0 && !model.RoleJoints(JointRole::kGaze).empty();
  optical_axis_L_ = model.camera().optical_axis_L;
  std::tie(gaze_b1_L_, gaze_b2_L_) = Perpendiculars(optical_axis_L_);

  controlled_ = JointVector::Zero(n_);
  avoidance_ = JointVector::Zero(n_);
  base_mobility_ = JointVector::Zero(n_);
  q_centre_ = model.centre_configuration();
  for (int j = 0; j < n_; ++j) {
    const Joint& joint = model.joint(j);
    if (joint.role == JointRole::kBase) continue;  // walking moves these, never the controller
    controlled_[j] = 1.0;
    avoidance_[j] = joint.avoidance ? 1.0 : 0.0;
    switch (joint.role) {
      case JointRole::kBody:
        base_mobility_[j] = joint.type == JointType::kPrismatic ? config_.torso_translation_mobility
                                                                : config_.torso_rotation_mobility;
        break;
      case JointRole::kGaze: base_mobility_[j] = config_.head_mobility; break;
      case JointRole::kLimb:
      case JointRole::kBase: base_mobility_[j] = config_.arm_mobility; break;
    }
  }
  if (avoidance_.sum() == 0.0) throw ModelError("model '" + model.name() + "': no joint is marked avoidance");
  mobility_ = base_mobility_;
  avoid_mobility_ = mobility_.cwiseProduct(avoidance_);

  // The limbs and the torso as the model declares them (the world's first segments are the
  // model's, in its order).
  const EndEffector& right = model.end_effectors()[0];
  const EndEffector& left = model.end_effectors()[1];
  contacts_ = ContactGoals(world_, {right.limb_segments, left.limb_segments}, model.torso_segments());
  virtual_ = VirtualSegments(model, world_, {right.link, left.link}, {right.limb_links, left.limb_links});

  yellow_.resize(static_cast<size_t>(report_.capacity()));
  for (auto& g : goal_) g.setZero();
  for (auto& t : target_) t.setZero();
  for (auto& p : p_B_hold_) p.setZero();
  result_.qdot = JointVector::Zero(n_);
  for (const Hand hand : kHands) {
    result_.p_W_hand[Index(hand)].setZero();
    result_.p_W_reference[Index(hand)].setZero();
    result_.p_W_target[Index(hand)].setZero();
    result_.p_W_shoulder[Index(hand)].setZero();
    result_.p_W_contact[Index(hand)].setZero();
    result_.p_W_hand_surface[Index(hand)].setZero();
  }
  q_ = JointVector::Zero(n_);
  task_.J = RowsJacobian<kTaskRows>::Zero(kTaskRows, n_);
  task_.W_t.segment<2>(6).setConstant(config_.gaze_task_weight);
  qp_row_weight_.setOnes();
  qp_joint_weight_ = JointVector::Ones(n_);
  if (gaze_task_) {
    qp_row_weight_.segment<2>(6).setConstant(config_.qp_gaze_weight);
    for (const int j : model.RoleJoints(JointRole::kGaze)) qp_joint_weight_[j] = config_.qp_gaze_weight;
  }
  hand_task_.J = RowsJacobian<kHandRows>::Zero(kHandRows, n_);
  J_point_.resize(3, n_);
  J_omega_.resize(3, n_);
  J_y_.resize(1, n_);
  xi_ = xi_t_ = qdot_wbm_ = qdot_ca_ = qdot_blend_ = lo_ = hi_ = JointVector::Zero(n_);
  path_start_ = path_goal_ = q_path_ = JointVector::Zero(n_);
}

TargetStatus Controller::SetTarget(Hand hand, const Vector3d& p_WT) {
  if (!p_WT.allFinite()) return TargetStatus::kRejected;
  Vector3d p = p_WT;
  const bool clamped = ClampToBall(kinematics_.X_WB().translation(), config_.max_target_range, p);
  target_[Index(hand)] = p;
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

void Controller::Reset() {
  for (const Hand hand : kHands) {
    started_[Index(hand)] = false;
    has_goal_[Index(hand)] = false;
    goal_pending_[Index(hand)] = false;
  }
  on_path_ = {};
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
  UpdateTargets();
  UpdateGazeCapsules();
  world_.UpdatePoses(kinematics_);
  // near(): the pairs below d_safe, for multi-pair's xi_ca. Paper mode's xi_ca acts on the
  // closest pair alone, so it needs near() only for the yellow pairs (d <= d_a), and the broad
  // phase then skips every pair farther than d_a.
  const double near_threshold =
      config_.mode == AvoidanceMode::kPaper ? std::nextafter(config_.d_a, kInf) : config_.d_safe;
  world_.Evaluate(near_threshold, report_, config_.safety_filter ? config_.d_a : -kInf);
  UpdateContactGoals();
  SelectPairs();

  JointLimitMobility(model_, q_, base_mobility_, mobility_);
  avoid_mobility_ = mobility_.cwiseProduct(avoidance_);
  r.qp = QpResult{};
  FillAvoidRows();
  BuildConstraints();
  if (gaze_task_) {
    StepTasks(task_);
  } else {
    StepTasks(hand_task_);
  }
  Filter();
  if (!r.qdot.allFinite()) {
    r.status = StepStatus::kNumericalFailure;
    r.qdot.setZero();
  }
  return r;
}

void Controller::UpdateTargets() {
  // A pending goal starts its line from where the hand is now, or, far from the hand, a path
  // through a goal posture (goal_posture.h).
  StepResult& r = result_;
  std::array<bool, kNumHands> new_goal{};
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const Vector3d p_hand = kinematics_.PointInWorld(model_.points()[static_cast<size_t>(tip_point_[h])]);
    r.p_W_hand[h] = p_hand;
    if (!started_[h]) p_B_hold_[h] = kinematics_.X_BW() * p_hand;
    started_[h] = true;
    const Arm& arm = arm_[h];
    r.p_W_shoulder[h] = arm.shoulder_link == kWorld ? p_hand : Vector3d(kinematics_.X_WL(arm.shoulder_link).translation());
    if (!has_goal_[h]) {
      goal_[h] = kinematics_.X_WB() * p_B_hold_[h];
      target_[h] = goal_[h];
      pointing_[h] = false;
      trajectory_[h].Hold(goal_[h]);
    }
    if (goal_pending_[h]) {
      pointing_[h] = config_.pointing && arm.shoulder_link != kWorld &&
                     PointingGoal(r.p_W_shoulder[h], target_[h], config_.pointing_reach * arm.length_m, goal_[h]);
      if (pointing_[h]) ClearPointingGoalOfGazeCapsules(h);
      goal_pending_[h] = false;
      new_goal[h] = true;
    }
  }
  PlanPosturePath(new_goal);
  if (on_path_[0] || on_path_[1]) FollowPosturePath();
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const Vector3d& p_hand = r.p_W_hand[h];
    if (new_goal[h] && !on_path_[h]) trajectory_[h].Start(p_hand, goal_[h]);
    trajectory_[h].Advance(config_.dt);
    r.p_W_reference[h] = trajectory_[h].position();
    r.p_W_target[h] = goal_[h];
    r.pointing[h] = pointing_[h];
    r.posture_path[h] = on_path_[h];
    r.error_m[h] = (p_hand - goal_[h]).norm();
    target_error_m_[h] = pointing_[h] ? (p_hand - target_[h]).norm() : r.error_m[h];
  }
}

void Controller::PlanPosturePath(const std::array<bool, kNumHands>& new_goal) {
  if (!config_.goal_posture_search || (!new_goal[0] && !new_goal[1])) return;
  // A goal far from its hand, other than a pointing goal, is searched; a hand already on a path
  // is searched again from here, so that the new path keeps leading it.
  std::array<bool, kNumHands> search{};
  for (size_t h = 0; h < kNumHands; ++h) {
    const bool far = (goal_[h] - result_.p_W_hand[h]).norm() > config_.posture_search_distance;
    search[h] = new_goal[h] ? far && !pointing_[h] : on_path_[h];
  }
  on_path_ = {};
  if (!search[0] && !search[1]) return;
  // No detour where the direct way gets there.
  if (posture_search_.DirectWayReaches(q_, goal_, search) || !posture_search_.Search(q_, goal_, search, path_goal_)) return;
  path_start_ = q_;
  double longest = 0.0;  // rad or m, the largest joint move
  for (Eigen::Index j = 0; j < n_; ++j) longest = std::max(longest, std::abs(path_goal_[j] - path_start_[j]));
  path_duration_s_ = std::max(kMinPathDurationS, longest / config_.posture_path_speed);
  path_point_ = result_.p_W_hand;
  path_braking_ = false;
  path_time_s_ = 0.0;
  path_ticks_ = 0;
  path_lag_m_ = {};
  on_path_ = search;
}

void Controller::FollowPosturePath() {
  // The reference of a hand on the path is its tip at the posture s of the way along the
  // straight joint path (only the arm joints move along it; the rest is today's q). Each tick
  // restarts the hand's line there, as 10 Hz goals do; at the end the line goes to the goal.
  // The path waits for a hand that lags (held by a damper, or slower than the path): a path
  // that ran ahead would hand it a straight line through whatever held it. Every
  // kPathRecheckTicks the direct way is tried from here: once it gets there, the detour ends.
  if (!path_braking_ && ++path_ticks_ % kPathRecheckTicks == 0) {
    path_braking_ = posture_search_.DirectWayReaches(q_, goal_, on_path_);
  }
  if (path_braking_) {
    // The hands brake onto their last path points (the line's bounded deceleration), then turn
    // to their goals: turning at speed would jump the reference's velocity (joint accelerations
    // of 400-600 rad/s^2 in the reaching benchmark).
    bool slow = true;
    for (size_t h = 0; h < kNumHands; ++h) {
      if (!on_path_[h]) continue;
      trajectory_[h].Start(result_.p_W_hand[h], path_point_[h]);
      slow = slow && trajectory_[h].velocity().norm() <= kPathHandOverSpeed;
    }
    if (!slow) return;
    for (size_t h = 0; h < kNumHands; ++h) {
      if (on_path_[h]) trajectory_[h].Start(result_.p_W_hand[h], goal_[h]);
    }
    on_path_ = {};
    path_braking_ = false;
    return;
  }
  const double lag = std::max(path_lag_m_[0], path_lag_m_[1]);
  path_time_s_ += config_.dt * std::clamp(1.0 - lag / kPathLagM, kMinPathRate, 1.0);
  const double s = std::min(1.0, path_time_s_ / path_duration_s_);
  q_path_ = q_;
  for (const Hand hand : kHands) {
    if (!on_path_[Index(hand)]) continue;
    for (const int j : posture_search_.arm_joints(hand)) q_path_[j] = path_start_[j] + s * (path_goal_[j] - path_start_[j]);
  }
  ForwardKinematics(model_, q_path_, path_kinematics_);
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    if (!on_path_[h]) continue;
    const Vector3d p_ref =
        s < 1.0 ? path_kinematics_.PointInWorld(model_.points()[static_cast<size_t>(tip_point_[h])]) : goal_[h];
    trajectory_[h].Start(result_.p_W_hand[h], p_ref);
    path_point_[h] = p_ref;
    path_lag_m_[h] = (result_.p_W_hand[h] - p_ref).norm();
    if (s >= 1.0) on_path_[h] = false;
  }
}

bool Controller::GazeOrigin(Vector3d& p_WC) const {
  // A point fixed in B when one is set, else the camera (none: no capsules).
  if (virtual_.has_fixed_origin()) {
    p_WC = kinematics_.X_WB() * virtual_.p_B_origin();
    return true;
  }
  if (camera_point_ < 0) return false;
  p_WC = kinematics_.PointInWorld(model_.points()[static_cast<size_t>(camera_point_)]);
  return true;
}

void Controller::ClearPointingGoalOfGazeCapsules(size_t h) {
  // The cameras' lines of sight converge with the pointing ray at the target, so the hand
  // extended along the ray meets a gaze capsule first: the goal moves back along the ray until
  // the hand there keeps d_a from every capsule, but not nearer the shoulder than half the
  // ray's first length (an arm folded onto the body points at nothing).
  Vector3d p_WC;
  if (!virtual_.gaze_capsules_enabled() || !GazeOrigin(p_WC)) return;
  const GazeCapsuleParameters p{config_.gaze_margin, config_.gaze_radius, config_.grasp_radius};
  std::array<Capsule, kNumHands> capsules;
  std::array<bool, kNumHands> on{};
  for (size_t k = 0; k < kNumHands; ++k) on[k] = has_goal_[k] && GazeCapsule(p_WC, target_[k], kInf, p, capsules[k]);
  const Vector3d p_S = result_.p_W_shoulder[h];
  const Vector3d ray = goal_[h] - p_S;
  const double reach = ray.norm();
  if (!(reach > 0.0)) return;
  const auto clear = [&](double s) {
    const Sphere hand{p_S + ray * (s / reach), hand_radius_[h]};
    for (size_t k = 0; k < kNumHands; ++k) {
      if (on[k] && SphereCapsuleDistance(hand, capsules[k]).distance < config_.d_a) return false;
    }
    return true;
  };
  constexpr double kStepM = 0.005;
  double s = reach;
  while (s - kStepM >= 0.5 * reach && !clear(s)) s -= kStepM;
  goal_[h] = p_S + ray * (s / reach);
}

void Controller::UpdateGazeCapsules() {
  Vector3d p_WC = Vector3d::Zero();
  const bool has_origin = GazeOrigin(p_WC);
  const GazeCapsuleParameters p{config_.gaze_margin, config_.gaze_radius, config_.grasp_radius};
  // The capsules end at the targets the cameras see, not at a pointing goal short of them.
  virtual_.UpdateGazeCapsules(world_, has_origin ? &p_WC : nullptr, has_goal_, target_, target_error_m_, p,
                              result_.gaze_capsule_on);
}

ContactGoalParameters Controller::contact_parameters() const {
  return {config_.contact_goals, config_.d_a, config_.d_b, config_.damper_stop, config_.grasp_radius};
}

void Controller::UpdateContactGoals() {
  StepResult& r = result_;
  std::array<HandGoal, kNumHands> goals;
  for (size_t h = 0; h < kNumHands; ++h) goals[h] = {has_goal_[h], goal_[h], trajectory_[h].position()};
  const Vector3d forward_W = kinematics_.X_WL(model_.upper_body_link()).linear() * model_.torso_forward_U();
  contacts_.Update(world_, goals, forward_W, contact_parameters());
  for (const Hand hand : kHands) {
    const ContactGoal& goal = contacts_.goal(hand);
    r.contact[Index(hand)] = goal.active;
    r.p_W_contact[Index(hand)] = goal.p_W_contact;
    r.p_W_hand_surface[Index(hand)] = goal.p_W_hand_surface;
  }
}

void Controller::SelectPairs() {
  // The closest pair and the blend (Eq. 1, 3, 14).
  StepResult& r = result_;
  r.num_evaluated = report_.num_evaluated;
  r.closest = report_.closest;
  r.d = report_.num_evaluated > 0 ? report_.closest.distance : kInf;
  r.closest_a = r.num_evaluated > 0 ? std::string_view(world_.segment_name(r.closest.segment_a)) : std::string_view();
  r.closest_b = r.num_evaluated > 0 ? std::string_view(world_.segment_name(r.closest.segment_b)) : std::string_view();
  r.f = BlendingCoefficient(r.d, config_.d_a, config_.d_b);
  r.zone = ZoneOf(r.d, config_.d_a, config_.d_b);
  r.force = VirtualForce(r.d, config_.d_a, config_.k);
  if (contacts_.any()) {
    // A contact pair blends over [d_s, rest]. Paper mode: the closest pair's f; multi-pair: the
    // largest of every pair's own f(d_i).
    const ContactGoalParameters p = contact_parameters();
    r.f = r.num_evaluated > 0 ? contacts_.PairBlend(r.closest, p) : 0.0;
    if (config_.mode == AvoidanceMode::kMultiPair) {
      for (const SegmentDistance& pair : report_.near()) r.f = std::max(r.f, contacts_.PairBlend(pair, p));
    }
    r.force = VirtualForce(r.d, contacts_.RestDistance(r.closest, config_.d_a), config_.k);
  }
  num_yellow_ = 0;
  for (const SegmentDistance& pair : report_.near()) {
    if (pair.distance <= config_.d_a) yellow_[static_cast<size_t>(num_yellow_++)] = pair;
  }
  // Closest first, so that the avoidance rows keep the most urgent pairs when capped.
  std::sort(yellow_.begin(), yellow_.begin() + num_yellow_,
            [](const SegmentDistance& x, const SegmentDistance& y) { return x.distance < y.distance; });
  r.yellow_pairs = {yellow_.data(), static_cast<size_t>(num_yellow_)};
}

template <int Rows>
void Controller::StepTasks(TaskSpace<Rows>& task) {
  StepResult& r = result_;
  BuildTasks(task);
  if (config_.mode == AvoidanceMode::kQp) {
    TaskQp(task);
    return;
  }
  WholeBodyMotion(task);
  ScaleToVelocityLimits(qdot_wbm_);
  if (r.f > 0.0) {
    CollisionAvoidance(task);
    ScaleToVelocityLimits(qdot_ca_);
    BlendVelocity(r.f, qdot_ca_, qdot_wbm_, qdot_blend_);
  } else {
    r.num_avoid_rows = 0;
    qdot_blend_ = qdot_wbm_;
  }
}

template <int Rows>
void Controller::BuildTasks(TaskSpace<Rows>& task) {
  StepResult& r = result_;
  for (const Hand hand : kHands) {
    const size_t h = Index(hand);
    const int link = model_.points()[static_cast<size_t>(tip_point_[h])].link;
    const int row = 3 * static_cast<int>(h);
    if (r.contact[h]) {
      // The hand's surface point closest to the contact point reaches for it: with the tip the
      // rigid forearm-hand rod would touch with its wrist end first and stop short.
      PointTaskRows(model_, kinematics_, link, r.p_W_hand_surface[h], r.p_W_contact[h], nullptr, controlled_,
                    config_.task_gain, config_.max_task_speed, J_point_, row, task);
    } else {
      const Vector3d v_ref = trajectory_[h].velocity();
      PointTaskRows(model_, kinematics_, link, r.p_W_hand[h], trajectory_[h].position(), &v_ref, controlled_,
                    config_.task_gain, config_.max_task_speed, J_point_, row, task);
    }
  }
  r.p_W_gaze = has_gaze_point_ ? gaze_point_ : Vector3d(0.5 * (target_[0] + target_[1]));
  if constexpr (Rows == kTaskRows) {
    const BodyPoint& camera = model_.points()[static_cast<size_t>(camera_point_)];
    r.gaze_error_rad = GazeTaskRows(model_, kinematics_, camera, optical_axis_L_, gaze_b1_L_, gaze_b2_L_, r.p_W_gaze,
                                    controlled_, config_.gaze_gain, J_point_, J_omega_, 3 * kNumHands, task);
  } else {
    r.gaze_error_rad = 0.0;
  }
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
    // d-dot = J_y qdot + n . (v_A - v_B): segments moving within their links (the walking legs)
    // change d too, and the avoidance and dampers must see it.
    avoid_drift_[i] = pair.nhat_BA_W.dot(world_.SegmentPointVelocity(pair.segment_a, pair.p_WA) -
                                         world_.SegmentPointVelocity(pair.segment_b, pair.p_WB));
  }
}

int Controller::AvoidRowOf(const SegmentDistance& pair) const {
  for (int i = 0; i < num_rows_; ++i) {
    const SegmentDistance& row = yellow_[static_cast<size_t>(i)];
    if (row.segment_a == pair.segment_a && row.segment_b == pair.segment_b) return i;
  }
  return -1;
}

void Controller::NullspaceGradient(bool closest_pair_only) {
  JointCentreGradient(q_, q_centre_, controlled_, config_.alpha_jc, xi_);
  // xi_ca for the closest pair (paper) or every pair closer than d_safe (multi-pair, qp); a
  // yellow pair's J_y is the row FillAvoidRows built.
  auto add_collision_gradient = [&](const SegmentDistance& pair) {
    if (!(pair.distance < config_.d_safe)) return;
    const int row = AvoidRowOf(pair);
    if (row >= 0) {
      J_y_ = J_force_.row(row);
    } else {
      RelativeNormalJacobian(model_, kinematics_, pair.link_a, pair.p_WA, pair.link_b, pair.p_WB, pair.nhat_BA_W,
                             model_.all_joints(), J_y_.row(0));
      J_y_ = J_y_.cwiseProduct(avoidance_.transpose());
    }
    AddCollisionGradient(J_y_, pair.distance, config_.d_safe, config_.alpha_ca, config_.avoidance_damping,
                         avoid_mobility_, xi_);
  };
  if (closest_pair_only) {
    if (report_.num_evaluated > 0) add_collision_gradient(report_.closest);
  } else {
    for (const SegmentDistance& pair : report_.near()) add_collision_gradient(pair);
  }
}

template <int Rows>
void Controller::WholeBodyMotion(TaskSpace<Rows>& task) {
  NullspaceGradient(config_.mode == AvoidanceMode::kPaper);
  WholeBodyVelocity(task, mobility_, config_.damping_epsilon, config_.max_damping, xi_, qdot_wbm_);
  result_.damped_directions = task.inverse.num_damped();
}

template <int Rows>
void Controller::TaskQp(const TaskSpace<Rows>& task) {
  // The metric is this tick's mobility, scaled down near a limit as in the other modes: with the
  // joints' own mobility they ran into the box at speed (peak acceleration 500 rad/s^2 in
  // target_inside_body, 27 with the scaled one) and reached fewer goals (83 % of 200 against 87 %).
  StepResult& r = result_;
  NullspaceGradient(/*closest_pair_only=*/false);
  TaskQpObjective<Rows>(task, qp_row_weight_.template head<Rows>(), qp_joint_weight_, mobility_, controlled_, xi_,
                        config_.qp_damping, r.qdot, config_.qp_smoothing, H_qp_, c_qp_);
  r.qp = qp_.Solve(H_qp_, c_qp_, lo_, hi_, G_damper_, h_, qdot_blend_);
  r.num_avoid_rows = 0;
  for (int i = 0; i < static_cast<int>(G_damper_.rows()); ++i) r.num_avoid_rows += qp_.row_multiplier(i) > 0.0 ? 1 : 0;
  r.damped_directions = 0;
  // Not optimal (the constraints contradict each other: a pair inside d_s, q outside a limit):
  // the safety filter takes the last iterate, as it takes the blend in the other modes.
}

template <int Rows>
void Controller::CollisionAvoidance(const TaskSpace<Rows>& task) {
  // Rows: the closest pair (paper) or every yellow pair weighted by its own f(d_i), so that a
  // pair entering at d_a (f = 0) fades in instead of switching the projector (multi-pair).
  const bool paper = config_.mode == AvoidanceMode::kPaper;
  const int rows = paper ? std::min(num_rows_, 1) : num_rows_;
  result_.num_avoid_rows = rows;
  if (rows == 0) {
    qdot_ca_.setZero();
    return;
  }
  avoid_weight_.resize(rows);
  avoid_force_.resize(rows);
  for (int i = 0; i < rows; ++i) {
    const double d = avoid_distance_[i];
    avoid_weight_[i] = paper ? 1.0 : BlendingCoefficient(d, config_.d_a, config_.d_b);
    // F = k (rest - d) (Eq. 3; rest = d_a but for a contact pair), plus what an approaching leg
    // takes away (a receding one is not followed).
    const double rest = contacts_.RestDistance(yellow_[static_cast<size_t>(i)], config_.d_a);
    avoid_force_[i] = VirtualForce(d, rest, config_.k) + std::max(0.0, -avoid_drift_[i]);
  }
  TargetGradient(task, config_.alpha_t, mobility_, xi_t_);
  AvoidanceVelocity(J_avoid_, J_force_, rows, avoid_weight_, avoid_force_, avoidance_, mobility_, xi_t_,
                    config_.avoidance_damping, avoidance_buffers_, qdot_ca_);
}

void Controller::ScaleToVelocityLimits(JointVector& qdot) const {
  // Scaling the whole vector keeps the direction of motion (the task's path); clamping each
  // joint would bend it and make joints chatter between their limits near a singularity.
  double scale = 1.0;
  for (int j = 0; j < n_; ++j) {
    const double v = std::abs(qdot[j]);
    if (v > model_.velocity_limits()[j]) scale = std::min(scale, model_.velocity_limits()[j] / v);
  }
  qdot *= scale;
}

void Controller::BuildConstraints() {
  // The box: velocity limits, and joint-limit dampers that let a joint cover a fraction of its
  // distance to a limit per tick.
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
  if (!config_.safety_filter && config_.mode != AvoidanceMode::kQp) {
    G_damper_.resize(0, n_);
    h_.resize(0);
    return;
  }
  // Velocity dampers J_y qdot + drift >= -xi (d - d_s) / (d_a - d_s): on every avoidance row,
  // then on the yellow pairs beyond kMaxAvoidRows and the further primitive pairs of yellow
  // segment pairs (closing one pair of capsules must not close the next). The qp mode has no
  // virtual force to hold pairs out of the orange zone, so its dampers stop at d_b (a pair
  // inside it is pushed back out at up to xi (d_b - d) / (d_a - d_b)).
  const double stop = config_.mode == AvoidanceMode::kQp ? config_.d_b : config_.damper_stop;
  const double span = config_.d_a - stop;
  auto bound = [&](double distance, double drift) {
    return -config_.damper_speed * (distance - stop) / span - drift;
  };
  const int extra_yellow = num_yellow_ - num_rows_;
  const int rows = std::min(kMaxDamperRows, num_yellow_ + static_cast<int>(report_.near_primitives().size()));
  G_damper_.resize(rows, n_);
  h_.resize(rows);
  G_damper_.topRows(num_rows_) = J_avoid_;
  for (int i = 0; i < num_rows_; ++i) h_[i] = bound(avoid_distance_[i], avoid_drift_[i]);
  for (int i = num_rows_; i < rows; ++i) {
    const int k = i - num_rows_;
    const SegmentDistance& pair = k < extra_yellow ? yellow_[static_cast<size_t>(num_rows_ + k)]
                                                   : report_.near_primitives()[static_cast<size_t>(k - extra_yellow)];
    RelativeNormalJacobian(model_, kinematics_, pair.link_a, pair.p_WA, pair.link_b, pair.p_WB, pair.nhat_BA_W,
                           model_.all_joints(), G_damper_.row(i));
    G_damper_.row(i) = G_damper_.row(i).cwiseProduct(controlled_.transpose());
    const double drift = pair.nhat_BA_W.dot(world_.SegmentPointVelocity(pair.segment_a, pair.p_WA) -
                                            world_.SegmentPointVelocity(pair.segment_b, pair.p_WB));
    h_[i] = bound(pair.distance, drift);
  }
}

void Controller::Filter() {
  StepResult& r = result_;
  if (!config_.safety_filter) {
    r.qdot = qdot_blend_.cwiseMax(lo_).cwiseMin(hi_);
    r.filter.correction = (r.qdot - qdot_blend_).norm();
    r.filter.active = r.filter.correction > 0.0;
    return;
  }
  r.filter = FilterVelocity(qdot_blend_, mobility_, lo_, hi_, G_damper_, h_, r.qdot);
}

}  // namespace pointguard::control
