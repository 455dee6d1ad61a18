#pragma once
// A small dense strictly convex QP, solved exactly by the dual active-set method of Goldfarb
// and Idnani (Math. Programming 27, 1983), the method of quadprog and of the QP layers of
// TSID and OpenSoT:
//
//   minimise   1/2 x^T H x + c^T x
//   subject to lo <= x <= hi            (per variable)
//              A x >= b                 (one row per constraint)
//
// Why this method: it starts from the unconstrained minimum and adds only the constraints that
// the iterate violates, so the usual step (a few dampers and joint bounds active) costs one
// Cholesky factorisation and a handful of rank-one updates; it ends in finitely many steps with
// the exact optimum, or says the constraints are infeasible. Every buffer is sized at compile
// time: Solve() never touches the heap.
//
// The factors kept between iterations (Goldfarb-Idnani's notation): H^-1 = J J^T with
// J = L^-T Q, and J^T N = [R; 0] for the normals N of the active constraints (R upper
// triangular). Adding or dropping a constraint updates J and R by Givens rotations.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>

#include "pointguard/control/pseudo_inverse.h"

namespace pointguard::control {

enum class QpStatus {
  kOptimal,
  kInfeasible,      // no x satisfies the constraints (x is the last iterate)
  kIterationLimit,  // the active set cycled past the budget (never seen; x is the last iterate)
  kNotConvex,       // H is not positive definite
};
const char* QpStatusName(QpStatus status);

struct QpResult {
  QpStatus status = QpStatus::kOptimal;
  int iterations = 0;     // constraints added or dropped
  int active = 0;         // active constraints at the end
};

class DenseQp {
 public:
  static constexpr int kMaxVariables = kMaxJoints;
  static constexpr int kMaxRows = kMaxDamperRows;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxVariables, kMaxVariables>;

  // H: n x n, symmetric positive definite (only its lower triangle is read); c, lo, hi: n;
  // A: m x n, b: m (m <= kMaxRows). lo[j] = -inf or hi[j] = +inf drop that bound. At the
  // optimum the bounds hold exactly and the rows to 1e-10.
  QpResult Solve(const Matrix& H, const JointVector& c, const JointVector& lo, const JointVector& hi,
                 const DamperJacobian& A, const DamperVector& b, JointVector& x);

  // The multiplier of general row i (>= 0; 0 when the row is not active) after Solve.
  double row_multiplier(int i) const;

 private:
  // Constraint k: rows 0..m-1 are A's, then x_j >= lo_j (m + j), then -x_j >= -hi_j (m + n + j).
  static constexpr int kMaxConstraints = kMaxRows + 2 * kMaxVariables;

  double Slack(int k, const JointVector& x) const;
  void NormalTimesJ(int k, JointVector& d) const;  // d = J^T n_k
  double NormalDot(int k, const JointVector& v) const;
  bool AddActive(JointVector& d);  // d = J^T n_p; false if n_p depends on the active normals
  void DropActive(int position);

  int n_ = 0, m_ = 0;
  const JointVector* lo_ = nullptr;
  const JointVector* hi_ = nullptr;
  const DamperJacobian* A_ = nullptr;
  const DamperVector* b_ = nullptr;
  Eigen::LLT<Matrix> llt_{kMaxVariables};
  Matrix J_, R_;
  int num_active_ = 0;
  std::array<int, kMaxVariables> active_{};      // constraint index per active position
  std::array<double, kMaxVariables + 1> u_{};    // multipliers per active position (+ the entering one)
  std::array<double, kMaxRows> row_multiplier_{};
};

}  // namespace pointguard::control
