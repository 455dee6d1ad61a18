#pragma once
// Weighted, damped pseudo-inverses for the controllers, sized at compile time so that the
// 200 Hz step never touches the heap.
//
//   J# = W^-1 J^T (J W^-1 J^T + D)^-1
//
// W^-1 (a diagonal "mobility" per joint) decides which joints do the work: a zero mobility
// freezes a joint (the heel DOFs, which only walking moves). D is the damping:
// - SelectivelyDampedInverse (the task-space inverse of the whole-body motion) damps only the
//   directions whose singular value falls below `epsilon`, by up to `max_damping`^2, ramping
//   in as sigma^2 falls (Nakamura's singularity-robust inverse, applied per singular
//   direction as in Maciejewski & Klein): away from singularities J J# = I exactly, at a
//   stretched-out arm the output stays bounded and finite.
// - RowDampedInverse (the collision-avoidance rows) adds a per-row damping: a row whose
//   weight w falls to 0 fades out continuously (damping mu^2 / w), which is what lets the
//   multi-pair mode add and drop pairs without a jump.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace pointguard::control {

inline constexpr int kMaxJoints = 32;     // the largest model the controllers accept
inline constexpr int kMaxAvoidRows = 16;  // collision-avoidance rows (pairs) per step
// Velocity-damper rows per step: every yellow pair, and each further primitive pair of a
// yellow segment pair that is inside d_a too (a multi-capsule fit).
inline constexpr int kMaxDamperRows = 64;

// Joint-space vectors and Jacobians of at most kMaxJoints columns, stored in place.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
template <int Rows>
using RowsJacobian = Eigen::Matrix<double, Rows, Eigen::Dynamic, 0, Rows, kMaxJoints>;
using AvoidJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAvoidRows, kMaxJoints>;
using AvoidVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAvoidRows, 1>;
using DamperJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDamperRows, kMaxJoints>;
using DamperVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDamperRows, 1>;

template <int Rows>
class SelectivelyDampedInverse {
 public:
  using Jacobian = RowsJacobian<Rows>;
  using TaskVector = Eigen::Matrix<double, Rows, 1>;
  using Matrix = Eigen::Matrix<double, Rows, Rows>;

  // Factorises J (Rows x n) with the joint mobilities w_inv (n, >= 0). epsilon: singular
  // value below which damping starts (same unit as J); max_damping: the damping reached at
  // sigma = 0. Allocation-free, never fails: every output is finite for finite input.
  void Compute(const Jacobian& J, const JointVector& w_inv, double epsilon, double max_damping);

  // x = J# y.
  template <typename Out>
  void Apply(const TaskVector& y, Out& x) const {
    const TaskVector z = cholesky_ ? TaskVector(llt_.solve(y)) : TaskVector(inverse_ * y);
    x.noalias() = WinvJt_ * z;
  }

  int num_damped() const { return num_damped_; }  // damped singular directions
  // Whether the last Compute fell back to the full eigendecomposition.
  bool eigendecomposed() const { return !cholesky_; }

 private:
  // Keeps a zero row (an unset task) at a zero output instead of 0/0.
  static constexpr double kFloor = 1e-12;
  // Inverse iteration: converged when |M x - rho x| <= kTolerance * trace; kShift keeps a
  // singular M factorisable on a cold start; past kMaxIterations (eigenvalues too close to separate quickly)
  // the eigendecomposition takes over.
  static constexpr double kTolerance = 1e-14;
  static constexpr double kShift = 1e-10;
  static constexpr double kWarmShift = 0.999;  // of the warm start's Rayleigh quotient
  static constexpr int kMaxIterations = 40;

  // Adds mu^2 v v^T to `damped` for every eigen-direction (sigma^2, v) of A below eps2, found
  // from the smallest up: inverse iteration gives the smallest eigenpair of M, which is then
  // lifted out of the way (M += trace v v^T) until M - eps2 I is positive definite (Cholesky
  // succeeds: nothing below eps2 is left). False when an iteration does not converge.
  bool FindDampedDirections(const Matrix& A, double eps2, double max2, Matrix& damped);

  // x = (L L^T)^-1 x with L the lower triangle of `llt` (Eigen's own solve is not inlined, and
  // the iteration above is mostly this).
  static void SolveInPlace(const Matrix& llt, TaskVector& x) {
    for (int i = 0; i < Rows; ++i) {
      double v = x[i];
      for (int j = 0; j < i; ++j) v -= llt(i, j) * x[j];
      x[i] = v / llt(i, i);
    }
    for (int i = Rows - 1; i >= 0; --i) {
      double v = x[i];
      for (int j = i + 1; j < Rows; ++j) v -= llt(j, i) * x[j];
      x[i] = v / llt(i, i);
    }
  }

  Eigen::Matrix<double, Eigen::Dynamic, Rows, 0, kMaxJoints, Rows> WinvJt_;
  Eigen::LLT<Matrix> llt_;
  Eigen::SelfAdjointEigenSolver<Matrix> solver_;
  Matrix inverse_;
  Matrix warm_ = Matrix::Zero();  // directions FindDampedDirections found last, in order
  int num_warm_ = 0;
  bool cholesky_ = false;
  int num_damped_ = 0;
};

template <int Rows>
void SelectivelyDampedInverse<Rows>::Compute(const Jacobian& J, const JointVector& w_inv, double epsilon,
                                             double max_damping) {
  WinvJt_.noalias() = w_inv.asDiagonal() * J.transpose();
  Matrix A;
  A.noalias() = J * WinvJt_;
  const double eps2 = epsilon * epsilon;
  const double max2 = max_damping * max_damping;
  // J# = W^-1 J^T (A + D)^-1, D = sum of mu^2 v v^T over A's eigen-directions v with
  // sigma^2 < eps^2. A task of two hands and a gaze has one or two such directions at most
  // postures, so they are found alone (FindDampedDirections) and A + D is factorised by
  // Cholesky; a full eigendecomposition costs several times more, and is the fallback.
  Matrix damped = A;
  if (FindDampedDirections(A, eps2, max2, damped)) {
    llt_.compute(damped + kFloor * Matrix::Identity());
    cholesky_ = true;
    return;
  }
  cholesky_ = false;
  solver_.compute(A);
  const auto& s = solver_.eigenvalues();  // sigma^2, ascending
  TaskVector inv;
  num_damped_ = 0;
  for (int i = 0; i < Rows; ++i) {
    const double sigma2 = std::max(0.0, s[i]);
    double mu2 = 0.0;
    if (sigma2 < eps2) {
      mu2 = max2 * (1.0 - sigma2 / eps2);
      ++num_damped_;
    }
    inv[i] = 1.0 / (sigma2 + mu2 + kFloor);
  }
  const auto& V = solver_.eigenvectors();
  inverse_.noalias() = V * inv.asDiagonal() * V.transpose();
}

template <int Rows>
bool SelectivelyDampedInverse<Rows>::FindDampedDirections(const Matrix& A, double eps2, double max2,
                                                          Matrix& damped) {
  num_damped_ = 0;
  const double scale = A.trace() + eps2;  // above every eigenvalue of A
  Matrix M = A;
  for (int found = 0; found < Rows; ++found) {
    llt_.compute(M - eps2 * Matrix::Identity());
    if (llt_.info() == Eigen::Success) return true;
    // Any start works: one orthogonal to the smallest direction converges to another, which
    // is lifted in turn, and the smallest is found in a later round. The last call's
    // direction (the 200 Hz step's J barely moves between calls) is the start, and its
    // Rayleigh quotient (never below the smallest eigenvalue) the shift: just under it, M -
    // shift I is still positive definite at nearly every call and the iteration converges in
    // about three steps instead of seven (at the shift near 0 of a cold start, eleven).
    TaskVector x = TaskVector::LinSpaced(1.0, 2.0).normalized();
    bool factorised = false;
    if (found < num_warm_) {
      x = warm_.col(found);
      const double rho_warm = x.dot(M.lazyProduct(x));
      llt_.compute(M - (kWarmShift * rho_warm) * Matrix::Identity());
      factorised = llt_.info() == Eigen::Success;
    }
    if (!factorised) {
      llt_.compute(M + kShift * scale * Matrix::Identity());
      if (llt_.info() != Eigen::Success) return false;
    }
    double rho = 0.0;
    bool converged = false;
    for (int iteration = 0; iteration < kMaxIterations && !converged; ++iteration) {
      SolveInPlace(llt_.matrixLLT(), x);
      x.normalize();
      const TaskVector Mx = M.lazyProduct(x);
      rho = x.dot(Mx);
      converged = (Mx - rho * x).norm() <= kTolerance * scale;
    }
    if (!converged) return false;
    warm_.col(found) = x;
    num_warm_ = std::max(num_warm_, found + 1);
    const double sigma2 = std::max(0.0, rho);
    if (sigma2 < eps2) {
      damped.noalias() += (max2 * (1.0 - sigma2 / eps2)) * x * x.transpose();
      ++num_damped_;
    }
    M.noalias() += scale * x * x.transpose();
  }
  return true;
}

// The two task spaces' inverses are compiled once, in pseudo_inverse.cpp: their
// eigendecomposition fallback is seconds of compile time in every file that would instantiate it.
extern template class SelectivelyDampedInverse<6>;
extern template class SelectivelyDampedInverse<8>;

// J# of m <= kMaxAvoidRows rows with per-row weights w in (0, 1]: D = diag(mu^2 / w).
class RowDampedInverse {
 public:
  // J: m rows of an AvoidJacobian (the matrix or its top rows).
  template <typename Derived>
  void Compute(const Eigen::MatrixBase<Derived>& J, const JointVector& w_inv, const AvoidVector& row_weight,
               double mu) {
    rows_ = static_cast<int>(J.rows());
    WinvJt_.resize(J.cols(), J.rows());
    WinvJt_.noalias() = w_inv.asDiagonal() * J.transpose();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAvoidRows, kMaxAvoidRows> A(rows_, rows_);
    A.noalias() = J * WinvJt_;
    for (int i = 0; i < rows_; ++i) A(i, i) += mu * mu / std::max(row_weight[i], 1e-9);
    llt_.compute(A);
  }
  // x = J# y (y has m entries).
  template <typename Out>
  void Apply(const AvoidVector& y, Out& x) const {
    AvoidVector z = llt_.solve(y);
    x.noalias() = WinvJt_ * z;
  }

 private:
  int rows_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxAvoidRows> WinvJt_;
  Eigen::LLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAvoidRows, kMaxAvoidRows>> llt_{kMaxAvoidRows};
};

}  // namespace pointguard::control
