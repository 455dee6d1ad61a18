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

  // Factorises J (Rows x n) with the joint mobilities w_inv (n, >= 0). epsilon: singular
  // value below which damping starts (same unit as J); max_damping: the damping reached at
  // sigma = 0. Allocation-free, never fails: every output is finite for finite input.
  void Compute(const Jacobian& J, const JointVector& w_inv, double epsilon, double max_damping) {
    WinvJt_.noalias() = w_inv.asDiagonal() * J.transpose();
    const Eigen::Matrix<double, Rows, Rows> A = J * WinvJt_;
    solver_.compute(A);
    const auto& s = solver_.eigenvalues();  // sigma^2, ascending
    const double eps2 = epsilon * epsilon;
    const double max2 = max_damping * max_damping;
    Eigen::Matrix<double, Rows, 1> inv;
    num_damped_ = 0;
    min_singular_value_ = std::sqrt(std::max(0.0, s[0]));
    for (int i = 0; i < Rows; ++i) {
      const double sigma2 = std::max(0.0, s[i]);
      double mu2 = 0.0;
      if (sigma2 < eps2) {
        mu2 = max2 * (1.0 - sigma2 / eps2);
        ++num_damped_;
      }
      // The floor keeps a zero row (an unset task) at a zero output instead of 0/0.
      inv[i] = 1.0 / (sigma2 + mu2 + 1e-12);
    }
    const auto& V = solver_.eigenvectors();
    inverse_.noalias() = V * inv.asDiagonal() * V.transpose();
  }

  // x = J# y.
  template <typename Out>
  void Apply(const TaskVector& y, Out& x) const {
    const TaskVector z = inverse_ * y;
    x.noalias() = WinvJt_ * z;
  }

  int num_damped() const { return num_damped_; }              // damped singular directions
  double min_singular_value() const { return min_singular_value_; }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, Rows, 0, kMaxJoints, Rows> WinvJt_;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Rows, Rows>> solver_;
  Eigen::Matrix<double, Rows, Rows> inverse_;
  int num_damped_ = 0;
  double min_singular_value_ = 0.0;
};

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
