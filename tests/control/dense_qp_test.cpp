// DenseQp: closed forms, the KKT conditions on random problems (a certificate of optimality for
// a convex QP), the safety filter's solver on the problems both can solve, infeasibility, and
// no heap allocation.
#include "pointguard/control/dense_qp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "pointguard/control/safety_filter.h"
#include "support/allocation_counter.h"

namespace pointguard::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  DenseQp::Matrix H;
  JointVector c, lo, hi;
  DamperJacobian A;
  DamperVector b;
};

// A random strictly convex problem whose constraints x0 satisfies (so it is feasible), with
// some bounds infinite and some rows tight at x0's neighbourhood.
Problem RandomProblem(std::mt19937_64& rng, int n, int m) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Problem p;
  Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n + 2, n, [&] { return normal(rng); });
  p.H = M.transpose() * M + 0.01 * Eigen::MatrixXd::Identity(n, n);
  p.c = JointVector::NullaryExpr(n, [&] { return 3.0 * normal(rng); });
  JointVector x0 = JointVector::NullaryExpr(n, [&] { return 0.3 * normal(rng); });
  p.lo.resize(n);
  p.hi.resize(n);
  for (int j = 0; j < n; ++j) {
    p.lo[j] = unit(rng) < 0.2 ? -kInf : x0[j] - unit(rng);
    p.hi[j] = unit(rng) < 0.2 ? kInf : x0[j] + unit(rng);
  }
  p.A = DamperJacobian::NullaryExpr(m, n, [&] { return normal(rng); });
  p.b = p.A * x0 - DamperVector::NullaryExpr(m, [&] { return 0.5 * unit(rng); });
  return p;
}

// Primal feasibility, dual feasibility, stationarity and complementarity to within tol.
void ExpectKkt(const Problem& p, const DenseQp& qp, const JointVector& x, double tol) {
  const int n = static_cast<int>(x.size()), m = static_cast<int>(p.A.rows());
  JointVector residual = p.H * x + p.c;  // = A^T lambda + mu_lo - mu_hi at the optimum
  for (int i = 0; i < m; ++i) {
    const double lambda = qp.row_multiplier(i);
    const double slack = p.A.row(i).dot(x) - p.b[i];
    EXPECT_GE(slack, -tol) << "row " << i;
    EXPECT_GE(lambda, -tol) << "row " << i;
    EXPECT_LE(std::abs(lambda * slack), tol) << "row " << i;
    residual -= lambda * p.A.row(i).transpose();
  }
  for (int j = 0; j < n; ++j) {
    EXPECT_GE(x[j], p.lo[j] - tol) << "x" << j;
    EXPECT_LE(x[j], p.hi[j] + tol) << "x" << j;
    const bool at_lo = x[j] <= p.lo[j] + tol, at_hi = x[j] >= p.hi[j] - tol;
    if (at_lo && !at_hi) {
      EXPECT_GE(residual[j], -tol) << "x" << j << " at its lower bound";
    } else if (at_hi && !at_lo) {
      EXPECT_LE(residual[j], tol) << "x" << j << " at its upper bound";
    } else if (!at_lo && !at_hi) {
      EXPECT_NEAR(residual[j], 0.0, tol) << "x" << j << " free";
    }
  }
}

TEST(DenseQp, WithoutConstraintsItIsTheUnconstrainedMinimum) {
  DenseQp::Matrix H(2, 2);
  H << 4, 1, 1, 3;
  JointVector c(2), lo = JointVector::Constant(2, -kInf), hi = JointVector::Constant(2, kInf), x;
  c << 1, 2;
  const DamperJacobian A(0, 2);
  const DamperVector b(0);
  DenseQp qp;
  const QpResult r = qp.Solve(H, c, lo, hi, A, b, x);
  EXPECT_EQ(r.status, QpStatus::kOptimal);
  EXPECT_EQ(r.active, 0);
  const Eigen::Vector2d expected = -Eigen::Matrix2d(H).inverse() * Eigen::Vector2d(c);
  EXPECT_NEAR(x[0], expected[0], 1e-12);
  EXPECT_NEAR(x[1], expected[1], 1e-12);
}

TEST(DenseQp, ADiagonalProblemIsClampedToItsBox) {
  const int n = 5;
  DenseQp::Matrix H = Eigen::VectorXd::LinSpaced(n, 1.0, 3.0).asDiagonal();
  JointVector c(n), lo = JointVector::Constant(n, -0.5), hi = JointVector::Constant(n, 0.5), x;
  c << 3, -0.2, 0.4, -9, 0;
  const DamperJacobian A(0, n);
  const DamperVector b(0);
  DenseQp qp;
  ASSERT_EQ(qp.Solve(H, c, lo, hi, A, b, x).status, QpStatus::kOptimal);
  for (int j = 0; j < n; ++j) EXPECT_NEAR(x[j], std::clamp(-c[j] / H(j, j), -0.5, 0.5), 1e-12) << j;
}

TEST(DenseQp, RandomProblemsMeetTheKktConditions) {
  std::mt19937_64 rng(7);
  DenseQp qp;
  int with_active = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 30, m = trial % 40;
    const Problem p = RandomProblem(rng, n, m);
    JointVector x;
    const QpResult r = qp.Solve(p.H, p.c, p.lo, p.hi, p.A, p.b, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << "trial " << trial;
    with_active += r.active > 0 ? 1 : 0;
    ExpectKkt(p, qp, x, 1e-7);
  }
  EXPECT_GT(with_active, 250) << "the problems must exercise the active set";
}

// The safety filter's problem, min 1/2 sum (x - x_des)^2 / w, as H = W, c = -W x_des. Its
// dual coordinate ascent stops at the first iterate that meets every row (to 1e-9), which is not
// always the optimum: the exact solver is never worse, and agrees where the filter's stop is it.
TEST(DenseQp, IsNeverWorseThanTheSafetyFiltersSolverOnItsProblems) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.1, 1.0);
  DenseQp qp;
  int compared = 0, same = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 4 + trial % 20, m = 1 + trial % 8;
    JointVector w = JointVector::NullaryExpr(n, [&] { return unit(rng); });
    JointVector x_des = JointVector::NullaryExpr(n, [&] { return normal(rng); });
    JointVector lo = JointVector::Constant(n, -1.0), hi = JointVector::Constant(n, 1.0);
    DamperJacobian G = DamperJacobian::NullaryExpr(m, n, [&] { return normal(rng); });
    DamperVector h = DamperVector::NullaryExpr(m, [&] { return -unit(rng); });  // x = 0 is feasible
    JointVector x_filter, x_qp;
    const SafetyFilterResult filter = FilterVelocity(x_des, w, lo, hi, G, h, x_filter);
    if (!filter.converged || filter.scaled) continue;
    const DenseQp::Matrix H = w.cwiseInverse().asDiagonal();
    const JointVector c = -(w.cwiseInverse().cwiseProduct(x_des));
    ASSERT_EQ(qp.Solve(H, c, lo, hi, G, h, x_qp).status, QpStatus::kOptimal) << "trial " << trial;
    EXPECT_GE((G * x_qp - h).minCoeff(), -1e-9) << "trial " << trial;
    const auto objective = [&](const JointVector& x) { return 0.5 * (x - x_des).cwiseAbs2().cwiseQuotient(w).sum(); };
    EXPECT_LE(objective(x_qp), objective(x_filter) * (1.0 + 1e-8) + 1e-12) << "trial " << trial;
    ++compared;
    same += (x_qp - x_filter).norm() < 1e-6 ? 1 : 0;
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(same, compared / 3) << "both solve one problem: most of the time they must agree";
}

TEST(DenseQp, ContradictoryConstraintsAreInfeasible) {
  DenseQp::Matrix H = DenseQp::Matrix::Identity(2, 2);
  JointVector c = JointVector::Zero(2), lo = JointVector::Constant(2, -kInf), hi(2), x;
  hi << 0.0, kInf;
  DamperJacobian A(1, 2);
  A << 1, 0;  // x0 >= 1 against x0 <= 0
  DamperVector b(1);
  b << 1.0;
  DenseQp qp;
  EXPECT_EQ(qp.Solve(H, c, lo, hi, A, b, x).status, QpStatus::kInfeasible);
}

TEST(DenseQp, AnIndefiniteHessianIsReported) {
  DenseQp::Matrix H(2, 2);
  H << 1, 0, 0, -1;
  JointVector c = JointVector::Zero(2), lo = JointVector::Constant(2, -1), hi = JointVector::Constant(2, 1), x;
  DenseQp qp;
  EXPECT_EQ(qp.Solve(H, c, lo, hi, DamperJacobian(0, 2), DamperVector(0), x).status, QpStatus::kNotConvex);
}

TEST(DenseQp, SolveAllocatesNothing) {
  std::mt19937_64 rng(3);
  std::vector<Problem> problems;
  for (int i = 0; i < 20; ++i) problems.push_back(RandomProblem(rng, 32, 64));
  DenseQp qp;
  JointVector x;
  double checksum = 0.0;
  ::pointguard::testing::AllocationCounter counter;
  for (const Problem& p : problems) {
    qp.Solve(p.H, p.c, p.lo, p.hi, p.A, p.b, x);
    checksum += x.sum();
  }
  EXPECT_EQ(counter.Stop(), 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace pointguard::control
