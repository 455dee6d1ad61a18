// Tests of the collision-avoiding whole-body controller (control/controller.h) and its parts:
// blending, pseudo-inverses, target trajectories, the safety filter; and the proof that a
// Step allocates nothing.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "pointguard/control/blending.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/pseudo_inverse.h"
#include "pointguard/control/safety_filter.h"
#include "pointguard/control/target_trajectory.h"
#include "support/allocation_counter.h"
#include "support/robot_files.h"

namespace pointguard::control {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

using ::pointguard::testing::Humanoid;

// Integrates the controller for `seconds`, enforcing nothing: the controller must do it.
VectorXd RunFor(Controller& controller, VectorXd q, double seconds) {
  const int ticks = static_cast<int>(std::lround(seconds / controller.config().dt));
  for (int i = 0; i < ticks; ++i) q += controller.config().dt * controller.Step(q).qdot;
  return q;
}

TEST(Blending, CoefficientIsClampedAndContinuous) {
  EXPECT_EQ(BlendingCoefficient(0.05, 0.04, 0.01), 0.0);
  EXPECT_EQ(BlendingCoefficient(0.04, 0.04, 0.01), 0.0);
  EXPECT_NEAR(BlendingCoefficient(0.025, 0.04, 0.01), 0.5, 1e-12);
  EXPECT_EQ(BlendingCoefficient(0.01, 0.04, 0.01), 1.0);
  EXPECT_EQ(BlendingCoefficient(-0.5, 0.04, 0.01), 1.0) << "f must stay 1 below d_b, not grow past it";
  EXPECT_EQ(BlendingCoefficient(std::numeric_limits<double>::infinity(), 0.04, 0.01), 0.0);
  EXPECT_EQ(ZoneOf(0.05, 0.04, 0.01), Zone::kGreen);
  EXPECT_EQ(ZoneOf(0.02, 0.04, 0.01), Zone::kYellow);
  EXPECT_EQ(ZoneOf(0.005, 0.04, 0.01), Zone::kOrange);
  EXPECT_EQ(VirtualForce(0.05, 0.04, 10.0), 0.0);
  EXPECT_NEAR(VirtualForce(0.01, 0.04, 10.0), 0.3, 1e-12);
}

TEST(PseudoInverse, IsAnExactInverseAwayFromSingularities) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  RowsJacobian<8> J(8, 18);
  for (int i = 0; i < J.rows(); ++i)
    for (int j = 0; j < J.cols(); ++j) J(i, j) = normal(rng);
  JointVector w_inv = JointVector::Ones(18);
  SelectivelyDampedInverse<8> inverse;
  inverse.Compute(J, w_inv, 0.04, 0.04);
  EXPECT_EQ(inverse.num_damped(), 0);
  Eigen::Matrix<double, 8, 1> y = Eigen::Matrix<double, 8, 1>::Random();
  JointVector x(18);
  inverse.Apply(y, x);
  EXPECT_LT((J * x - y).norm(), 1e-9) << "J J# must be the identity for a well-conditioned J";
}

TEST(PseudoInverse, StaysBoundedAtASingularity) {
  RowsJacobian<8> J = RowsJacobian<8>::Zero(8, 18);
  J(0, 0) = 1.0;
  J(1, 0) = 1.0;  // rank 1: rows 0 and 1 are parallel, the rest empty
  SelectivelyDampedInverse<8> inverse;
  inverse.Compute(J, JointVector::Ones(18), 0.04, 0.04);
  Eigen::Matrix<double, 8, 1> y = Eigen::Matrix<double, 8, 1>::Ones();
  JointVector x(18);
  inverse.Apply(y, x);
  EXPECT_TRUE(x.allFinite());
  EXPECT_LT(x.norm(), 10.0) << "the damped inverse must not blow up on a rank-deficient J";
  EXPECT_GT(inverse.num_damped(), 0);
}

// J (8 x 18) with singular values `sigma` (random orthonormal directions) and mobilities w_inv.
RowsJacobian<8> JacobianWithSingularValues(const Eigen::Matrix<double, 8, 1>& sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(18, 18), b(8, 8);
  for (int i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
  for (int i = 0; i < b.size(); ++i) b.data()[i] = normal(rng);
  const Eigen::MatrixXd V = Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ();
  const Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(b).householderQ();
  return U * sigma.asDiagonal() * V.leftCols(8).transpose();
}

// The selectively damped inverse written out from its definition, one eigen-direction at a time.
JointVector ReferenceSelectivelyDamped(const RowsJacobian<8>& J, const JointVector& w_inv, double epsilon,
                                       double max_damping, const Eigen::Matrix<double, 8, 1>& y) {
  const Eigen::MatrixXd WinvJt = w_inv.asDiagonal() * J.transpose();
  const Eigen::MatrixXd A = J * WinvJt;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(A);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(8);
  for (int i = 0; i < 8; ++i) {
    const double sigma2 = std::max(0.0, eigen.eigenvalues()[i]);
    const double eps2 = epsilon * epsilon;
    const double mu2 = sigma2 < eps2 ? max_damping * max_damping * (1.0 - sigma2 / eps2) : 0.0;
    const Eigen::VectorXd v = eigen.eigenvectors().col(i);
    z += v * (v.dot(y) / (sigma2 + mu2 + 1e-12));
  }
  return WinvJt * z;
}

TEST(PseudoInverse, MatchesItsDefinitionOnBothSidesOfTheDampingThreshold) {
  // The inverse finds the damped directions alone and factorises by Cholesky, with a full
  // eigendecomposition as the fallback; every spectrum must give the definition's J#: one or
  // several directions below epsilon, none, a rank-deficient J, two nearly equal singular
  // values straddling epsilon (the fallback), a zero J.
  std::mt19937_64 rng(11);
  const double e = 0.04, max_damping = 0.04;
  using Spectrum = Eigen::Matrix<double, 8, 1>;
  std::vector<std::pair<std::string, Spectrum>> spectra;
  for (const double ratio : {0.0, 0.3, 0.99, 1.01, 1.5, 3.0, 30.0}) {
    spectra.push_back({"smallest " + std::to_string(ratio) + " epsilon",
                       (Spectrum() << ratio * e, 0.2, 0.5, 0.7, 1.0, 1.3, 2.0, 4.0).finished()});
  }
  spectra.push_back({"three below", (Spectrum() << 0.1 * e, 0.5 * e, 0.8 * e, 0.7, 1.0, 1.3, 2.0, 4.0).finished()});
  spectra.push_back({"rank 5", (Spectrum() << 0.0, 0.0, 0.0, 0.7, 1.0, 1.3, 2.0, 4.0).finished()});
  spectra.push_back({"straddling pair", (Spectrum() << 0.999 * e, 1.001 * e, 0.5, 0.7, 1.0, 1.3, 2.0, 4.0).finished()});
  spectra.push_back({"equal pair below", (Spectrum() << 0.5 * e, 0.5 * e, 0.5, 0.7, 1.0, 1.3, 2.0, 4.0).finished()});
  spectra.push_back({"zero", Spectrum::Zero()});
  for (const bool unit_mobilities : {true, false}) {
    for (const auto& [name, sigma] : spectra) {
      const RowsJacobian<8> J = JacobianWithSingularValues(sigma, rng);
      JointVector w_inv = JointVector::Ones(18);
      if (!unit_mobilities) {
        for (int j = 0; j < 18; ++j) w_inv[j] = 0.5 + 0.1 * j;  // mobilities weight the joints
      }
      const Eigen::Matrix<double, 8, 1> y = Eigen::Matrix<double, 8, 1>::Random();
      SelectivelyDampedInverse<8> inverse;
      inverse.Compute(J, w_inv, e, max_damping);
      JointVector x(18);
      inverse.Apply(y, x);
      const JointVector reference = ReferenceSelectivelyDamped(J, w_inv, e, max_damping, y);
      EXPECT_LT((x - reference).norm(), 1e-9 * (1.0 + reference.norm())) << name;
      // With unit mobilities J W^-1 J^T's eigenvalues are sigma^2 exactly: only the pair too
      // close to separate quickly needs the eigendecomposition, and the counts are known.
      if (!unit_mobilities) continue;
      EXPECT_EQ(inverse.eigendecomposed(), name == "straddling pair") << name;
      const int below = static_cast<int>((sigma.array() < e).count());
      EXPECT_EQ(inverse.num_damped(), below) << name;
    }
  }
}

TEST(PseudoInverse, WarmStartsMatchTheDefinitionAlongADriftingAndJumpingSequence) {
  // One inverse reused call after call, as the 200 Hz step does: its inverse iteration starts
  // from the last call's directions, shifted to just under their Rayleigh quotients. A slow
  // drift keeps that shift valid; a jump (the smallest singular value halved, directions
  // rotated, a direction appearing or leaving) makes it fail and fall back. Every call must
  // still give the definition's J#.
  std::mt19937_64 rng(17);
  const double e = 0.04, max_damping = 0.04;
  Eigen::Matrix<double, 8, 1> sigma;
  sigma << 0.3 * e, 0.7 * e, 0.5, 0.7, 1.0, 1.3, 2.0, 4.0;
  RowsJacobian<8> J = JacobianWithSingularValues(sigma, rng);
  JointVector w_inv = JointVector::Ones(18);
  for (int j = 0; j < 18; ++j) w_inv[j] = 0.5 + 0.1 * j;
  SelectivelyDampedInverse<8> inverse;
  std::normal_distribution<double> normal;
  for (int call = 0; call < 400; ++call) {
    if (call % 50 == 49) {
      Eigen::Matrix<double, 8, 1> jumped = sigma;
      jumped[0] *= (call / 50) % 2 == 0 ? 0.5 : 3.0;   // deeper, or out of the damped range
      J = JacobianWithSingularValues(jumped, rng);     // and new directions
    } else {
      for (int i = 0; i < J.rows(); ++i)
        for (int j = 0; j < J.cols(); ++j) J(i, j) += 1e-4 * normal(rng);
    }
    const Eigen::Matrix<double, 8, 1> y = Eigen::Matrix<double, 8, 1>::Random();
    inverse.Compute(J, w_inv, e, max_damping);
    JointVector x(18);
    inverse.Apply(y, x);
    const JointVector reference = ReferenceSelectivelyDamped(J, w_inv, e, max_damping, y);
    ASSERT_LT((x - reference).norm(), 1e-9 * (1.0 + reference.norm())) << "call " << call;
  }
}

TEST(PseudoInverse, IsContinuousWhereTheDampingStarts) {
  // Sweeping the smallest singular value through epsilon crosses from the eigen path to the
  // Cholesky shortcut; the output must not jump there.
  std::mt19937_64 rng(5);
  const double epsilon = 0.04;
  Eigen::Matrix<double, 8, 1> sigma;
  sigma << epsilon, 0.2, 0.5, 0.7, 1.0, 1.3, 2.0, 4.0;
  const RowsJacobian<8> J0 = JacobianWithSingularValues(sigma, rng);
  const Eigen::Matrix<double, 8, 1> y = Eigen::Matrix<double, 8, 1>::Random();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  JointVector previous;
  int damped_changes = 0, last_damped = -1;
  for (int k = -50; k <= 50; ++k) {
    Eigen::VectorXd s = svd.singularValues();
    s[7] = epsilon * (1.0 + 1e-4 * k);  // the smallest, through epsilon
    const RowsJacobian<8> J = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
    SelectivelyDampedInverse<8> inverse;
    inverse.Compute(J, JointVector::Ones(18), epsilon, 0.04);
    JointVector x(18);
    inverse.Apply(y, x);
    if (k > -50) {
      EXPECT_LT((x - previous).norm(), 1e-2 * x.norm()) << "step " << k;
    }
    if (last_damped >= 0 && inverse.num_damped() != last_damped) ++damped_changes;
    last_damped = inverse.num_damped();
    previous = x;
  }
  EXPECT_EQ(damped_changes, 1) << "the sweep must cross the threshold once";
}

TEST(TargetTrajectory, MovesOnAStraightLineWithBoundedSpeedAndArrives) {
  TargetTrajectory trajectory(0.4, 2.0);
  const Vector3d start(0.1, -0.2, 0.5), goal(0.4, 0.1, 0.9);
  trajectory.Start(start, goal);
  double previous_speed = 0.0;
  for (int i = 0; i < 1000 && !trajectory.arrived(); ++i) {
    trajectory.Advance(0.005);
    const Vector3d p = trajectory.position();
    const double off_line = ((p - start).cross(goal - start)).norm() / (goal - start).norm();
    EXPECT_LT(off_line, 1e-12);
    const double speed = trajectory.velocity().norm();
    EXPECT_LE(speed, 0.4 + 1e-12);
    // a dt per tick; the tick that lands on the goal may stop from up to 2 a dt (the
    // remainder of the last partial tick).
    const double bound = trajectory.arrived() ? 2.0 * 2.0 * 0.005 : 2.0 * 0.005;
    EXPECT_LE(std::abs(speed - previous_speed), bound + 1e-9) << "acceleration must stay bounded";
    previous_speed = speed;
  }
  EXPECT_TRUE(trajectory.arrived());
  EXPECT_EQ(trajectory.position(), goal);
}

TEST(SafetyFilter, LeavesAFeasibleVelocityUntouched) {
  JointVector x_des = JointVector::Constant(4, 0.5), w = JointVector::Ones(4);
  JointVector lo = JointVector::Constant(4, -1.0), hi = JointVector::Constant(4, 1.0), x(4);
  AvoidJacobian G = AvoidJacobian::Zero(1, 4);
  G(0, 0) = 1.0;
  AvoidVector h = AvoidVector::Constant(1, -0.2);
  const SafetyFilterResult r = FilterVelocity(x_des, w, lo, hi, G, h, x);
  EXPECT_FALSE(r.active);
  EXPECT_EQ(x, x_des);
}

TEST(SafetyFilter, EnforcesEveryRowAndBoundWithTheSmallestChange) {
  JointVector x_des(3), w = JointVector::Ones(3), lo = JointVector::Constant(3, -1.0), hi = JointVector::Constant(3, 1.0);
  x_des << -0.8, -0.8, 2.0;  // the last entry violates its bound
  AvoidJacobian G(2, 3);
  G << 1.0, 1.0, 0.0,  //
      1.0, -1.0, 0.0;
  AvoidVector h(2);
  h << -0.5, -0.1;
  JointVector x(3);
  const SafetyFilterResult r = FilterVelocity(x_des, w, lo, hi, G, h, x);
  EXPECT_TRUE(r.converged);
  EXPECT_GE((G * x - h).minCoeff(), -1e-9) << "every damper row must hold";
  EXPECT_EQ(x[2], 1.0);
  EXPECT_NEAR(x[0], -0.25, 1e-6);  // the projection of (-0.8, -0.8) onto x0 + x1 >= -0.5
  EXPECT_NEAR(x[1], -0.25, 1e-6);
}

TEST(Controller, ReachesAReachableTargetAndNeverMovesTheHeel) {
  const RobotModel& model = Humanoid();
  Controller controller(model, ControllerConfig::FromModel(model));
  const Vector3d goal(0.30, -0.20, 0.95);
  EXPECT_EQ(controller.SetTarget(Hand::kRight, goal), TargetStatus::kAccepted);
  VectorXd q = model.rest_configuration();
  for (int i = 0; i < 800; ++i) {
    const StepResult& r = controller.Step(q);
    for (const int j : model.GroupJoints("heel")) ASSERT_EQ(r.qdot[j], 0.0) << "the heel joints belong to walking";
    q += 0.005 * r.qdot;
  }
  EXPECT_LT(controller.result().error_m[0], 0.01) << "the right hand should reach a target in front of it";
  EXPECT_FALSE(controller.result().contact[0]) << "a goal 0.3 m in front of the body is reached with the tip";
}

// The smallest clearance of p from the torso segments (body, chest) in the controller's world.
double TorsoClearance(const Controller& controller, const Vector3d& p) {
  double clearance = std::numeric_limits<double>::infinity();
  for (const char* name : {"body", "chest"}) {
    for (const Primitive& prim : controller.world().WorldPrimitives(controller.world().FindSegment(name))) {
      clearance = std::min(clearance, (p - ClosestPointsOnSegments(prim.a, prim.b, p, p).c1).norm() - prim.radius);
    }
  }
  return clearance;
}

// Runs the right hand to `goal` for 5 s and returns the final gap between the hand's surface
// and the contact point (or, without contact goals, the closest point of the hand to `goal`).
// With retarget, the goal is set again every tick, as the closed loop does with its predictions.
double RunToContact(const ControllerConfig& config, const Vector3d& goal, double* min_d, bool* contact,
                    bool retarget = false) {
  const RobotModel& model = Humanoid();
  Controller controller(model, config);
  controller.SetTarget(Hand::kRight, goal);
  VectorXd q = model.rest_configuration();
  *min_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 1000; ++i) {
    if (retarget) controller.SetTarget(Hand::kRight, goal);
    const StepResult& r = controller.Step(q);
    *min_d = std::min(*min_d, r.d);
    q += config.dt * r.qdot;
  }
  const StepResult& r = controller.Step(q);
  *contact = r.contact[0];
  const Vector3d C = r.contact[0] ? r.p_W_contact[0] : goal;
  const Primitive hand = controller.world().WorldPrimitives(controller.world().FindSegment("r_hand"))[0];
  const double gap = (C - ClosestPointsOnSegments(hand.a, hand.b, C, C).c1).norm() - hand.radius;
  if (r.contact[0]) {
    EXPECT_NEAR(TorsoClearance(controller, C), std::max(config.d_b, TorsoClearance(controller, goal)), 1e-9)
        << "the contact point is the goal, or for a goal inside the torso the closest point d_b out";
    EXPECT_LT((r.p_W_hand_surface[0] - C).norm(), gap + 1e-9 + 1e-3);
  }
  return std::max(0.0, gap);
}

TEST(Controller, AGoalInsideTheTorsoBecomesAContactAtTheClosestClearPoint) {
  const ControllerConfig config = ControllerConfig::FromModel(Humanoid());
  double min_d = 0.0;
  bool contact = false;
  const Vector3d inside(0.03, -0.04, 0.72);  // in the abdomen
  const double gap = RunToContact(config, inside, &min_d, &contact);
  EXPECT_TRUE(contact);
  EXPECT_LT(gap, 0.005) << "the hand's surface should rest on the contact point";
  EXPECT_GT(min_d, config.damper_stop - 1e-9) << "the dampers hold every pair beyond d_s";

  // A goal re-set every tick restarts the line from the hand each time: it must engage all the same.
  bool retarget_contact = false;
  double retarget_min_d = 0.0;
  EXPECT_LT(RunToContact(config, inside, &retarget_min_d, &retarget_contact, true), 0.01);
  EXPECT_TRUE(retarget_contact);
  EXPECT_GT(retarget_min_d, config.damper_stop - 1e-9);

  ControllerConfig paper_mode = config;
  paper_mode.mode = AvoidanceMode::kPaper;
  bool paper_mode_contact = false;
  double paper_mode_min_d = 0.0;
  // Paper mode engages it too, but its single row ends on the forearm's pair with the body,
  // and the hand settles farther (19 mm when measured): safe, not within 1 cm.
  RunToContact(paper_mode, inside, &paper_mode_min_d, &paper_mode_contact);
  EXPECT_TRUE(paper_mode_contact);
  EXPECT_GT(paper_mode_min_d, config.damper_stop - 1e-9);

  ControllerConfig paper = config;
  paper.contact_goals = false;  // the paper's law: F pushes back out to d_a
  bool paper_contact = true;
  double paper_min_d = 0.0;
  RunToContact(paper, inside, &paper_min_d, &paper_contact);
  EXPECT_FALSE(paper_contact);
  EXPECT_GT(paper_min_d, 0.0);
}

TEST(Controller, AGoalInTheYellowZoneOfTheTorsoIsReachedWithTheHandSurface) {
  ControllerConfig config = ControllerConfig::FromModel(Humanoid());
  // A rigid trunk, so that the goal stays 2 cm from it (a mobile one would step back from it).
  config.torso_translation_mobility = 0.0;
  config.torso_rotation_mobility = 0.0;
  const Vector3d near(0.125, -0.04, 0.72);  // about 2 cm in front of the abdomen
  double min_d = 0.0, paper_min_d = 0.0;
  bool contact = false, paper_contact = true;
  const double gap = RunToContact(config, near, &min_d, &contact);
  ControllerConfig paper = config;
  paper.contact_goals = false;
  const double paper_gap = RunToContact(paper, near, &paper_min_d, &paper_contact);
  EXPECT_TRUE(contact);
  EXPECT_FALSE(paper_contact);
  EXPECT_LT(gap, 0.005) << "the hand should touch the goal with its surface";
  EXPECT_GT(paper_gap, gap + 0.005) << "with the paper's F = k (d_a - d) the hand stays out near d_a";
  EXPECT_GT(min_d, config.damper_stop - 1e-9);
}

// The qp mode states the safety filter's constraints itself: its optimum leaves the filter
// nothing to change, also with the arms crossed, a goal inside the body and a joint at a limit.
TEST(Controller, QpModeLeavesTheSafetyFilterNothingToDo) {
  const RobotModel& model = Humanoid();
  ControllerConfig config = ControllerConfig::FromModel(model);
  config.mode = AvoidanceMode::kQp;
  Controller controller(model, config);
  VectorXd q = model.rest_configuration();
  controller.SetTarget(Hand::kRight, Vector3d(0.25, 0.10, 0.80));  // across the body
  controller.SetTarget(Hand::kLeft, Vector3d(0.25, -0.10, 0.85));  // the arms must cross
  int constrained_ticks = 0;
  for (int i = 0; i < 1200; ++i) {
    if (i == 600) controller.SetTarget(Hand::kRight, Vector3d(0.02, -0.03, 0.72));  // inside the body
    const StepResult& r = controller.Step(q);
    ASSERT_EQ(r.qp.status, QpStatus::kOptimal) << "tick " << i;
    EXPECT_FALSE(r.filter.active) << "tick " << i << ": the filter corrected the qp's optimum by " << r.filter.correction;
    constrained_ticks += r.qp.active > 0 ? 1 : 0;
    q += config.dt * r.qdot;
  }
  EXPECT_GT(constrained_ticks, 100) << "the run must exercise the dampers and bounds";
}

// A goal low in the abdomen, left of the right hand's side: the multi-pair blend stops with the
// forearm against the body, 94 mm short (Scenario.DISABLED_TargetInsideBody...AcrossTheTorso);
// under the qp's dampers the forearm slides along the body and the hand gets there.
TEST(Controller, QpModeSlidesTheForearmAlongTheBodyToAContactGoal) {
  ControllerConfig config = ControllerConfig::FromModel(Humanoid());
  config.mode = AvoidanceMode::kQp;
  double min_d = 0.0;
  bool contact = false;
  EXPECT_LT(RunToContact(config, Vector3d(0.03, 0.02, 0.70), &min_d, &contact), 0.01);
  EXPECT_TRUE(contact);
  EXPECT_GT(min_d, config.d_b - 1e-3) << "the qp's dampers stop at d_b";
}

// qp_gaze_weight scales the gaze rows and the gaze joints' own damping and smoothing together:
// with the torso held, the head turns exactly as it would with equal weights.
TEST(Controller, QpGazeWeightLeavesTheHeadsOwnTrackingAsItWas) {
  const RobotModel& model = Humanoid();
  ControllerConfig config = ControllerConfig::FromModel(model);
  config.mode = AvoidanceMode::kQp;
  config.torso_translation_mobility = 0.0;
  config.torso_rotation_mobility = 0.0;
  auto head_path = [&](double gaze_weight) {
    ControllerConfig c = config;
    c.qp_gaze_weight = gaze_weight;
    Controller controller(model, c);
    controller.SetGazePoint(Vector3d(0.6, 0.4, 0.8));
    const VectorXd q = RunFor(controller, model.rest_configuration(), 1.0);
    return std::pair(q, controller.result().gaze_error_rad);
  };
  const auto [q_equal, error_equal] = head_path(1.0);
  const auto [q_light, error_light] = head_path(0.002);
  EXPECT_LT(error_light, 0.02);
  EXPECT_NEAR(error_light, error_equal, 1e-6);  // rad; the solver's tolerance, not the weight
  EXPECT_LT((q_light - q_equal).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(Controller, RejectsNonFiniteTargetsAndClampsAbsurdOnes) {
  const RobotModel& model = Humanoid();
  Controller controller(model, ControllerConfig::FromModel(model));
  const VectorXd q = model.rest_configuration();
  controller.Step(q);
  const Vector3d before = controller.target(Hand::kRight);
  EXPECT_EQ(controller.SetTarget(Hand::kRight, Vector3d(std::nan(""), 0, 1)), TargetStatus::kRejected);
  EXPECT_EQ(controller.SetTarget(Hand::kRight, Vector3d(0, std::numeric_limits<double>::infinity(), 1)),
            TargetStatus::kRejected);
  EXPECT_EQ(controller.target(Hand::kRight), before) << "a rejected target must not replace the last one";
  EXPECT_EQ(controller.SetTarget(Hand::kLeft, Vector3d(1e6, 0, 0)), TargetStatus::kClamped);
  EXPECT_LE(controller.target(Hand::kLeft).norm(), controller.config().max_target_range + 1e-9);
  const VectorXd q_end = RunFor(controller, q, 1.0);
  EXPECT_TRUE(q_end.allFinite());
}

TEST(Controller, NeverOutputsNanAtAStretchedOutSingularPosture) {
  const RobotModel& model = Humanoid();
  for (const AvoidanceMode mode : {AvoidanceMode::kPaper, AvoidanceMode::kMultiPair, AvoidanceMode::kQp}) {
    ControllerConfig config = ControllerConfig::FromModel(model);
    config.mode = mode;
    Controller controller(model, config);
    VectorXd q = model.rest_configuration();
    // Both arms straight out forward: the elbow at its limit 0, a singular arm.
    for (const char* j : {"r_elbow", "l_elbow", "r_shoulder_roll", "l_shoulder_roll", "r_shoulder_yaw"}) {
      q[model.JointIndex(j)] = 0.0;
    }
    q[model.JointIndex("r_shoulder_pitch")] = q[model.JointIndex("l_shoulder_pitch")] = -1.5708;
    controller.SetTarget(Hand::kRight, Vector3d(3.0, -0.17, 1.0));  // straight ahead, out of reach
    controller.SetTarget(Hand::kLeft, Vector3d(0.0, 0.17, 1.0 + 1e-7));
    for (int i = 0; i < 400; ++i) {
      const StepResult& r = controller.Step(q);
      ASSERT_TRUE(r.qdot.allFinite()) << "tick " << i << " in mode " << AvoidanceModeName(mode);
      q += 0.005 * r.qdot;
    }
  }
}

TEST(Controller, RejectsAnInvalidConfiguration) {
  const RobotModel& model = Humanoid();
  Controller controller(model, ControllerConfig::FromModel(model));
  VectorXd q = model.rest_configuration();
  q[5] = std::nan("");
  const StepResult& r = controller.Step(q);
  EXPECT_EQ(r.status, StepStatus::kInvalidState);
  EXPECT_TRUE(r.qdot.isZero());
  EXPECT_EQ(controller.Step(VectorXd::Zero(3)).status, StepStatus::kInvalidState);
}

TEST(Controller, ReportsTheClosestPairWithItsWitnessPoints) {
  const RobotModel& model = Humanoid();
  Controller controller(model, ControllerConfig::FromModel(model));
  const StepResult& r = controller.Step(model.rest_configuration());
  ASSERT_GT(r.num_evaluated, 0);
  EXPECT_FALSE(r.closest_a.empty());
  EXPECT_NEAR((r.closest.p_WA - r.closest.p_WB - r.d * r.closest.nhat_BA_W).norm(), 0.0, 1e-9);
  EXPECT_EQ(r.f, BlendingCoefficient(r.d, 0.04, 0.01));
}

TEST(Controller, GazeTurnsTheCameraTowardsThePoint) {
  const RobotModel& model = Humanoid();
  Controller controller(model, ControllerConfig::FromModel(model));
  controller.SetGazePoint(Vector3d(0.6, 0.4, 0.8));
  VectorXd q = model.rest_configuration();
  controller.Step(q);
  const double before = controller.result().gaze_error_rad;
  RunFor(controller, q, 2.0);
  EXPECT_GT(before, 0.3);
  EXPECT_LT(controller.result().gaze_error_rad, 0.02) << "the head should aim the camera at the gaze point";
}

TEST(Controller, ConfigFromModelRejectsUnknownGains) {
  RobotDescription description =
      ::pointguard::testing::LoadRobotDescriptionFile(::pointguard::testing::RobotModelPath("humanoid"));
  description.parameters.gains["no_such_gain"] = 1.0;
  const RobotModel model(description);
  EXPECT_THROW(ControllerConfig::FromModel(model), ModelError);
  ControllerConfig config;
  EXPECT_TRUE(config.Set("task_gain", 3.0));
  EXPECT_EQ(config.task_gain, 3.0);
  config.d_b = 0.05;
  EXPECT_THROW(config.Validate(), std::invalid_argument);
}

// Each bad value is named with the value as written; an absurd one fails on its own field, not
// on the next field that depends on it.
void ExpectRejectedWith(const ControllerConfig& config, const char* message) {
  try {
    config.Validate();
    ADD_FAILURE() << "accepted; expected: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), message);
  }
}

TEST(Controller, ConfigValidationNamesTheBadFieldAndValue) {
  ControllerConfig config;
  EXPECT_NO_THROW(config.Validate());
  config.dt = 1e-9;  // would be 5e9 ticks for a 5 s run
  ExpectRejectedWith(config, "controller config: dt: 1e-09 s is not in [0.0001, 0.05]");
  config.dt = 1.0;
  ExpectRejectedWith(config, "controller config: dt: 1 s is not in [0.0001, 0.05]");
  config = ControllerConfig{};
  config.d_a = 1e6;
  ExpectRejectedWith(config, "controller config: d_a: 1e+06 m: a yellow zone wider than 0.5 m would make the whole body one zone");
  config = ControllerConfig{};
  config.d_safe = 0.03;
  ExpectRejectedWith(config, "controller config: d_safe: 0.03 must be at least d_a (0.04)");
}

// Occlusion avoidance protects the lines of sight of the cameras the run has: from the head's
// camera point by default, from a point fixed in B (a dataset's T_BS) when set.
TEST(Controller, GazeCapsulesStartAtTheHeadCameraOrAtAPointFixedInB) {
  const RobotModel& model = Humanoid();
  Controller controller(model, ControllerConfig::FromModel(model));
  controller.SetGazeCapsulesEnabled(true);
  const Vector3d goal(0.45, -0.15, 1.0);
  controller.SetTarget(Hand::kRight, goal);
  const VectorXd q = model.rest_configuration();
  const int capsule = controller.world().FindSegment("gaze_right");
  ASSERT_GE(capsule, 0);
  controller.Step(q);
  ASSERT_TRUE(controller.result().gaze_capsule_on[0]);
  const Vector3d head_camera = controller.kinematics().PointInWorld(model.points()[static_cast<std::size_t>(model.PointIndex("camera"))]);
  EXPECT_LT((controller.world().WorldPrimitives(capsule)[0].a - head_camera).norm(), 1e-12);

  const Vector3d p_B(0.35, 0.05, 1.1);  // a rig in front of the robot
  EXPECT_FALSE(controller.SetGazeCapsuleOriginInB(Vector3d(0.0, std::nan(""), 0.0)));
  ASSERT_TRUE(controller.SetGazeCapsuleOriginInB(p_B));
  controller.Step(q);
  const Primitive moved = controller.world().WorldPrimitives(capsule)[0];
  EXPECT_LT((moved.a - controller.kinematics().X_WB() * p_B).norm(), 1e-12);
  EXPECT_LT((moved.b - goal).norm(), 1e-9 + controller.config().gaze_margin) << "it still ends at the goal";

  controller.UseHeadCameraForGazeCapsules();
  controller.Step(q);
  EXPECT_LT((controller.world().WorldPrimitives(capsule)[0].a - head_camera).norm(), 1e-12);
}

// Proves the 200 Hz path allocates nothing (Eigen's guard and a count of every heap
// allocation), across the three modes, virtual segments, targets and switches.
TEST(ControllerAllocation, StepAndRunTimeSettersAllocateNothing) {
  const RobotModel& model = Humanoid();
  for (const AvoidanceMode mode : {AvoidanceMode::kPaper, AvoidanceMode::kMultiPair, AvoidanceMode::kQp}) {
    ControllerConfig config = ControllerConfig::FromModel(model);
    config.mode = mode;
    config.pointing = true;
    config.goal_posture_search = true;
    Controller controller(model, config);
    VectorXd q = model.rest_configuration();
    VectorXd q_next = q;
    const Capsule object{Vector3d(0, -0.1, -0.12), Vector3d(0, 0.1, -0.12), 0.03};
    controller.Step(q);  // warm-up outside the guard (nothing lazy is expected, but be fair)
    ::pointguard::testing::AllocationCounter counter;
    controller.SetGazeCapsulesEnabled(true);
    controller.AttachObject(Hand::kRight, object);
    controller.SetTarget(Hand::kRight, Vector3d(0.25, 0.10, 0.80));  // across the body
    controller.SetTarget(Hand::kLeft, Vector3d(0.25, -0.10, 0.85));  // the arms must cross
    int near_ticks = 0, contact_ticks = 0, path_ticks = 0;
    for (int i = 0; i < 900; ++i) {
      if (i == 600) controller.SetTarget(Hand::kRight, Vector3d(-0.3, -0.25, 1.25));  // behind the shoulder: a path
      if (i == 300) {
        controller.SetTarget(Hand::kRight, Vector3d(0.02, -0.03, 0.72));  // inside the body
        controller.SetTarget(Hand::kLeft, Vector3d(1.5, 0.4, 1.3));      // out of reach: pointed at
        controller.SetGazePoint(Vector3d(0.5, 0.0, 0.9));
        controller.SetGazeCapsuleOriginInB(Vector3d(0.3, 0.0, 1.2));
        controller.DetachObject();
        controller.world().SetSegmentPose(model.SegmentIndex("r_thigh"), Eigen::Isometry3d::Identity());
      }
      const StepResult& r = controller.Step(q);
      near_ticks += r.yellow_pairs.empty() ? 0 : 1;
      contact_ticks += r.contact[0] ? 1 : 0;
      path_ticks += r.posture_path[0] || r.posture_path[1] ? 1 : 0;
      q_next.noalias() = q + 0.005 * r.qdot;
      q.swap(q_next);
    }
    EXPECT_EQ(counter.Stop(), 0) << "Step() allocated in mode " << AvoidanceModeName(mode);
    EXPECT_GT(near_ticks, 0) << "the run must exercise collision avoidance, not only the green zone";
    EXPECT_GT(contact_ticks, 0) << "the goal inside the body must exercise the contact goal";
    // Past 20 ticks (0.1 s) the path has tried the direct way again (DirectWayReaches) too.
    EXPECT_GT(path_ticks, 20) << "the far goal must exercise the goal-posture search, its path and its re-checks";
  }
}

}  // namespace
}  // namespace pointguard::control
