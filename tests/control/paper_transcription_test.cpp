// Paper mode against a straight transcription of the paper's Eq. 1-14, written out here with
// dynamic Eigen types and no code of the controller: the closest pair by brute force over the
// model's pairs, J_y = n^T (J_A - J_B), the plain weighted pseudo-inverses, xi_jc, xi_ca, xi_t,
// the CA velocity, the WBM velocity and the blend. Only the kinematics (FK, point Jacobians,
// tested against finite differences elsewhere) and the target line generator are shared.
//
// The project's additions are switched off (safety filter, contact goals) or reproduced as
// plainly (the joint-limit mobility, velocity-limit scaling, the joint-limit box), and the gaze
// point is put at the camera so that the gaze rows are empty: what is left is the paper.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <random>

#include "humanoid_fixture.h"
#include "pointguard/control/controller.h"

namespace pointguard::control {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

struct Pair {
  double d = std::numeric_limits<double>::infinity();
  int link_a = kWorld, link_b = kWorld;
  Vector3d p_WA, p_WB, n;  // n from B to A
};

Primitive InWorld(const Primitive& p, const Eigen::Isometry3d& X_WL) {
  Primitive w = p;
  w.a = X_WL * p.a;
  w.b = X_WL * p.b;
  return w;
}

// The closest of the model's pairs, primitive by primitive.
Pair ClosestPair(const RobotModel& model, const KinematicsWorkspace& ws) {
  Pair best;
  for (const SegmentPair& sp : model.collision_pairs()) {
    const Segment& A = model.segments()[static_cast<size_t>(sp.a)];
    const Segment& B = model.segments()[static_cast<size_t>(sp.b)];
    for (const Primitive& pa : A.primitives) {
      for (const Primitive& pb : B.primitives) {
        const SignedDistance s = PrimitiveDistance(InWorld(pa, ws.X_WL(A.link)), InWorld(pb, ws.X_WL(B.link)));
        if (s.distance < best.d) best = {s.distance, A.link, B.link, s.p_A, s.p_B, s.nhat_BA};
      }
    }
  }
  return best;
}

MatrixXd PointJ(const RobotModel& model, const KinematicsWorkspace& ws, int link, const Vector3d& p_W) {
  Eigen::Matrix3Xd J(3, model.num_joints());
  PointJacobian(model, ws, link, p_W, J);
  return J;
}

// W^-1 J^T (J W^-1 J^T + D)^-1, D diagonal.
MatrixXd WeightedPinv(const MatrixXd& J, const VectorXd& w_inv, const VectorXd& D) {
  const MatrixXd WJt = w_inv.asDiagonal() * J.transpose();
  MatrixXd A = J * WJt;
  A.diagonal() += D;
  return WJt * A.inverse();
}

void ScaleToLimits(const RobotModel& model, VectorXd& qdot) {
  double scale = 1.0;
  for (int j = 0; j < model.num_joints(); ++j) {
    const double v = model.velocity_limits()[j];
    if (std::abs(qdot[j]) > v) scale = std::min(scale, v / std::abs(qdot[j]));
  }
  qdot *= scale;
}

// One paper-mode step of Eq. 1-14 at q, for the hand goals p_W_goal (the first step after
// they were set).
VectorXd PaperStep(const RobotModel& model, const ControllerConfig& c, const VectorXd& q,
                   const std::array<Vector3d, 2>& p_W_goal, int* f_zone) {
  const int n = model.num_joints();
  KinematicsWorkspace ws(model);
  ForwardKinematics(model, q, ws);

  // Which joints move, and their weights W^-1: zero on the heel; the joint-limit mobility.
  VectorXd controlled = VectorXd::Zero(n), avoidance = VectorXd::Zero(n), w_inv = VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const Joint& joint = model.joint(j);
    if (joint.role == JointRole::kBase) continue;
    controlled[j] = 1.0;
    avoidance[j] = joint.avoidance ? 1.0 : 0.0;
    double base = c.arm_mobility;
    if (joint.role == JointRole::kBody) {
      base = joint.type == JointType::kPrismatic ? c.torso_translation_mobility : c.torso_rotation_mobility;
    } else if (joint.role == JointRole::kGaze) {
      base = c.head_mobility;
    }
    const double l = joint.lower, u = joint.upper;
    const double dH = (u - l) * (u - l) * (2.0 * q[j] - u - l) / (4.0 * (u - q[j]) * (u - q[j]) * (q[j] - l) * (q[j] - l));
    w_inv[j] = base / (1.0 + std::abs(dH));
  }

  // The task: both hand tips on their reference lines (r_t), saturated feedback.
  MatrixXd J(6, n);
  VectorXd rdot(6), e(6);
  const char* tips[2] = {"r_hand_tip", "l_hand_tip"};
  for (int h = 0; h < 2; ++h) {
    const BodyPoint& tip = model.points()[static_cast<size_t>(model.PointIndex(tips[h]))];
    const Vector3d p = ws.PointInWorld(tip);
    TargetTrajectory line(c.trajectory_speed, c.trajectory_acceleration);
    line.Start(p, p_W_goal[static_cast<size_t>(h)]);
    line.Advance(c.dt);
    J.middleRows(3 * h, 3) = PointJ(model, ws, tip.link, p) * controlled.asDiagonal();
    Vector3d feedback = c.task_gain * (line.position() - p);
    if (feedback.norm() > c.max_task_speed) feedback *= c.max_task_speed / feedback.norm();
    e.segment(3 * h, 3) = feedback / c.task_gain;
    rdot.segment(3 * h, 3) = line.velocity() + feedback;
  }

  // The closest pair, its J_y (Eq. 2) on the avoidance joints, the blend (Eq. 14) and F (Eq. 3).
  const Pair pair = ClosestPair(model, ws);
  const MatrixXd J_y_all = pair.n.transpose() * (PointJ(model, ws, pair.link_a, pair.p_WA) -
                                                PointJ(model, ws, pair.link_b, pair.p_WB));
  const VectorXd J_y = (J_y_all.row(0).transpose().array() * controlled.array() * avoidance.array()).matrix();
  const double d = pair.d;
  const double f = d > c.d_a ? 0.0 : d <= c.d_b ? 1.0 : (c.d_a - d) / (c.d_a - c.d_b);
  *f_zone = f == 0.0 ? 0 : f == 1.0 ? 2 : 1;
  const double F = d < c.d_a ? c.k * (c.d_a - d) : 0.0;
  const double mu2 = c.avoidance_damping * c.avoidance_damping;

  // Eq. 8-13: qdot_wbm = J# rdot + (I - J# J)(xi_jc + xi_ca).
  const VectorXd xi_jc = -c.alpha_jc * ((q - model.centre_configuration()).array() * controlled.array()).matrix();
  VectorXd xi_ca = VectorXd::Zero(n);
  if (d < c.d_safe) {
    const VectorXd w_a = (w_inv.array() * avoidance.array()).matrix();
    const double JWJ = J_y.dot(w_a.asDiagonal() * J_y);
    xi_ca = c.alpha_ca * (c.d_safe - d) * (w_a.asDiagonal() * J_y) / (JWJ + mu2);
  }
  const VectorXd xi = xi_jc + xi_ca;
  const MatrixXd J_pinv = WeightedPinv(J, w_inv, VectorXd::Zero(6));
  const MatrixXd N_wbm = MatrixXd::Identity(n, n) - J_pinv * J;
  VectorXd qdot_wbm = J_pinv * rdot + N_wbm * xi;
  ScaleToLimits(model, qdot_wbm);

  // Eq. 2-7: qdot_ca = J_y# F + N_ca xi_t, xi_t = -alpha_t W^-1 J^T (r - r_t).
  VectorXd qdot_ca = VectorXd::Zero(n);
  if (f > 0.0) {
    const MatrixXd Jy = J_y.transpose();
    const MatrixXd Jy_ctrl = (J_y_all.row(0).transpose().array() * controlled.array()).matrix().transpose();
    const MatrixXd Jy_force_pinv = WeightedPinv(Jy, avoidance, VectorXd::Constant(1, mu2));
    const MatrixXd Jy_null_pinv = WeightedPinv(Jy_ctrl, w_inv, VectorXd::Constant(1, mu2));
    const VectorXd xi_t = c.alpha_t * (w_inv.asDiagonal() * (J.transpose() * e));
    const MatrixXd N_ca = MatrixXd::Identity(n, n) - Jy_null_pinv * Jy_ctrl;
    qdot_ca = Jy_force_pinv * VectorXd::Constant(1, F) + N_ca * xi_t;
    ScaleToLimits(model, qdot_ca);
  }

  // Eq. 1, then the joint-limit box the controller always keeps.
  VectorXd qdot = f * qdot_ca + (1.0 - f) * qdot_wbm;
  for (int j = 0; j < n; ++j) {
    if (controlled[j] == 0.0) {
      qdot[j] = 0.0;
      continue;
    }
    const double v = model.velocity_limits()[j], rate = c.joint_limit_rate / c.dt;
    const double lo = std::max(-v, rate * (model.lower_limits()[j] - q[j]));
    double hi = std::min(v, rate * (model.upper_limits()[j] - q[j]));
    if (lo > hi) hi = lo;
    qdot[j] = std::clamp(qdot[j], lo, hi);
  }
  return qdot;
}

TEST(PaperTranscription, PaperModeStepEqualsTheEquationsWrittenOut) {
  const RobotModel& model = testing::Humanoid();
  ControllerConfig config = ControllerConfig::FromModel(model);
  config.mode = AvoidanceMode::kPaper;
  config.safety_filter = false;
  config.contact_goals = false;
  config.goal_posture_search = false;  // a reference above the equations, as contact goals are

  std::mt19937_64 rng(17);
  std::array<int, 3> compared{};  // postures per zone: green, yellow, orange
  int tried = 0;
  double worst = 0.0;
  while ((compared[0] < 3 || compared[1] < 3 || compared[2] < 3) && tried < 20000) {
    ++tried;
    // Around the rest posture, so that many postures come near a pair without crossing it.
    VectorXd q = model.rest_configuration();
    const VectorXd q_random = testing::RandomConfiguration(model, rng);
    const double blend = std::uniform_real_distribution<double>(0.0, 0.8)(rng);
    for (int j = 0; j < model.num_joints(); ++j) {
      if (model.joint(j).role != JointRole::kBase) q[j] += blend * (q_random[j] - q[j]);
    }
    KinematicsWorkspace ws(model);
    ForwardKinematics(model, q, ws);
    const Pair pair = ClosestPair(model, ws);
    const int zone = pair.d > config.d_a ? 0 : pair.d > config.d_b ? 1 : 2;
    if (pair.d < 0.0 || compared[static_cast<size_t>(zone)] >= 3) continue;

    Controller controller(model, config);
    std::array<Vector3d, 2> goal;
    const char* tips[2] = {"r_hand_tip", "l_hand_tip"};
    for (int h = 0; h < 2; ++h) {
      const Vector3d p = ws.PointInWorld(model.points()[static_cast<size_t>(model.PointIndex(tips[h]))]);
      goal[static_cast<size_t>(h)] = p + Vector3d(0.15, h == 0 ? 0.1 : -0.1, 0.1);
      controller.SetTarget(h == 0 ? Hand::kRight : Hand::kLeft, goal[static_cast<size_t>(h)]);
    }
    // The gaze point at the camera: the gaze rows are empty, the task is the paper's hands.
    controller.SetGazePoint(ws.PointInWorld(model.points()[static_cast<size_t>(model.PointIndex("camera"))]));
    const StepResult& result = controller.Step(q);
    ASSERT_EQ(result.status, StepStatus::kOk);
    // Only the two empty gaze rows may be damped: elsewhere J# is the plain pseudo-inverse.
    if (result.damped_directions != 2) continue;

    int zone_seen = -1;
    const VectorXd expected = PaperStep(model, config, q, goal, &zone_seen);
    ASSERT_EQ(zone_seen, zone);
    EXPECT_NEAR(result.d, pair.d, 1e-15);
    const double error = (VectorXd(result.qdot) - expected).cwiseAbs().maxCoeff();
    worst = std::max(worst, error);
    // The two inverses are factorised differently (an eigen-decomposition with the empty gaze
    // rows damped, against a plain inverse): rounding differs by about 1e-11, a wrong term by
    // more than 1e-6.
    EXPECT_LT(error, 1e-10) << "zone " << zone << ", d = " << pair.d << ": controller " << VectorXd(result.qdot).transpose()
                            << "\ntranscription " << expected.transpose();
    ++compared[static_cast<size_t>(zone)];
  }
  EXPECT_EQ(compared[0], 3) << "green postures compared";
  EXPECT_EQ(compared[1], 3) << "yellow postures compared";
  EXPECT_EQ(compared[2], 3) << "orange postures compared";
  RecordProperty("max_abs_difference", std::to_string(worst));
  std::printf("paper mode vs transcription: max |qdot difference| = %.3g over %d postures\n", worst,
              compared[0] + compared[1] + compared[2]);
}

}  // namespace
}  // namespace pointguard::control
