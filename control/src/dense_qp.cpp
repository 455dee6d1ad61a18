#include "pointguard/control/dense_qp.h"

#include <cmath>
#include <limits>

namespace pointguard::control {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kViolation = 1e-10;     // a constraint counts as violated below -this
constexpr double kDependent = 1e-24;     // |J2^T n|^2 below this: n lies in the active normals' span
constexpr double kDualPositive = 1e-14;  // r_i above this lowers an active multiplier

// The rotation (c, s) with c a + s b = hypot(a, b) and -s a + c b = 0, applied to columns
// (i, k) of M: M_i <- c M_i + s M_k, M_k <- -s M_i + c M_k.
void RotateColumns(DenseQp::Matrix& M, int rows, int i, int k, double c, double s) {
  for (int row = 0; row < rows; ++row) {
    const double a = M(row, i), b = M(row, k);
    M(row, i) = c * a + s * b;
    M(row, k) = -s * a + c * b;
  }
}

}  // namespace

const char* QpStatusName(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kIterationLimit: return "iteration_limit";
    case QpStatus::kNotConvex: return "not_convex";
  }
  return "not_convex";
}

double DenseQp::Slack(int k, const JointVector& x) const {
  if (k < m_) return A_->row(k).dot(x) - (*b_)[k];
  if (k < m_ + n_) return x[k - m_] - (*lo_)[k - m_];  // +inf for lo = -inf
  return (*hi_)[k - m_ - n_] - x[k - m_ - n_];
}

void DenseQp::NormalTimesJ(int k, JointVector& d) const {
  if (k < m_) {
    d.noalias() = J_.transpose() * A_->row(k).transpose();
  } else if (k < m_ + n_) {
    d = J_.row(k - m_).transpose();
  } else {
    d = -J_.row(k - m_ - n_).transpose();
  }
}

bool DenseQp::AddActive(JointVector& d) {
  // Rotate d's tail into d[q] (q = num_active_), carrying J along, so that J^T N gains the
  // column [d[0..q]; 0].
  const int q = num_active_;
  for (int j = n_ - 1; j > q; --j) {
    if (d[j] == 0.0) continue;
    const double h = std::hypot(d[j - 1], d[j]);
    const double c = d[j - 1] / h, s = d[j] / h;
    d[j - 1] = h;
    d[j] = 0.0;
    RotateColumns(J_, n_, j - 1, j, c, s);
  }
  if (d[q] * d[q] <= kDependent) return false;
  R_.col(q).head(q + 1) = d.head(q + 1);
  ++num_active_;
  return true;
}

void DenseQp::DropActive(int position) {
  // Remove R's column, then return the Hessenberg part to triangular by rotating rows (i, i+1)
  // of R and, to keep J^T N = [R; 0], columns (i, i+1) of J.
  for (int i = position; i + 1 < num_active_; ++i) {
    active_[static_cast<size_t>(i)] = active_[static_cast<size_t>(i + 1)];
    u_[static_cast<size_t>(i)] = u_[static_cast<size_t>(i + 1)];
    R_.col(i).head(i + 2) = R_.col(i + 1).head(i + 2);
  }
  --num_active_;
  for (int i = position; i < num_active_; ++i) {
    const double a = R_(i, i), b = R_(i + 1, i);
    if (b == 0.0) continue;
    const double h = std::hypot(a, b);
    const double c = a / h, s = b / h;
    R_(i, i) = h;
    R_(i + 1, i) = 0.0;
    for (int k = i + 1; k < num_active_; ++k) {
      const double top = R_(i, k), bottom = R_(i + 1, k);
      R_(i, k) = c * top + s * bottom;
      R_(i + 1, k) = -s * top + c * bottom;
    }
    RotateColumns(J_, n_, i, i + 1, c, s);
  }
}

double DenseQp::row_multiplier(int i) const { return row_multiplier_[static_cast<size_t>(i)]; }

QpResult DenseQp::Solve(const Matrix& H, const JointVector& c, const JointVector& lo, const JointVector& hi,
                        const DamperJacobian& A, const DamperVector& b, JointVector& x) {
  QpResult result;
  n_ = static_cast<int>(H.rows());
  m_ = static_cast<int>(A.rows());
  lo_ = &lo;
  hi_ = &hi;
  A_ = &A;
  b_ = &b;
  num_active_ = 0;
  row_multiplier_.fill(0.0);
  x.setZero(n_);

  llt_.compute(H);
  if (llt_.info() != Eigen::Success) {
    result.status = QpStatus::kNotConvex;
    return result;
  }
  // J = L^-T, by back substitution on L^T J = I (upper triangular).
  const auto& L = llt_.matrixLLT();
  J_.setZero(n_, n_);
  R_.setZero(n_, n_);
  for (int k = 0; k < n_; ++k) {
    J_(k, k) = 1.0 / L(k, k);
    for (int i = k - 1; i >= 0; --i) {
      double sum = 0.0;
      for (int l = i + 1; l <= k; ++l) sum += L(l, i) * J_(l, k);
      J_(i, k) = -sum / L(i, i);
    }
  }
  // The unconstrained minimum x = -H^-1 c = -J J^T c.
  JointVector d(n_), z(n_);
  d.noalias() = J_.transpose() * c;
  x.noalias() = -(J_ * d);

  std::array<bool, kMaxConstraints> is_active{};
  std::array<double, kMaxVariables> r{};
  const int num_constraints = m_ + 2 * n_;
  const int budget = 4 * num_constraints + 16;
  for (;;) {
    // The most violated constraint enters.
    int p = -1;
    double s_p = -kViolation;
    for (int k = 0; k < num_constraints; ++k) {
      if (is_active[static_cast<size_t>(k)]) continue;
      const double s = Slack(k, x);
      if (s < s_p) {
        s_p = s;
        p = k;
      }
    }
    if (p < 0) break;
    double u_p = 0.0;
    for (;;) {
      if (result.iterations++ >= budget) {
        result.status = QpStatus::kIterationLimit;
        result.active = num_active_;
        return result;
      }
      const int q = num_active_;
      NormalTimesJ(p, d);
      // Primal direction z = J2 d2 (the part of H^-1 n_p the active constraints leave free)
      // and dual direction r = R^-1 d1 (how the active multipliers change).
      z.noalias() = J_.rightCols(n_ - q) * d.tail(n_ - q);
      for (int i = q - 1; i >= 0; --i) {
        double sum = d[i];
        for (int k = i + 1; k < q; ++k) sum -= R_(i, k) * r[static_cast<size_t>(k)];
        r[static_cast<size_t>(i)] = sum / R_(i, i);
      }
      // Partial step: the first active multiplier to reach zero; full step: p becomes tight.
      double t_dual = kInfinity;
      int leaving = -1;
      for (int i = 0; i < q; ++i) {
        const double ri = r[static_cast<size_t>(i)];
        if (ri > kDualPositive && u_[static_cast<size_t>(i)] / ri < t_dual) {
          t_dual = u_[static_cast<size_t>(i)] / ri;
          leaving = i;
        }
      }
      const double zn = d.tail(n_ - q).squaredNorm();  // z . n_p
      const double t_primal = zn > kDependent ? -s_p / zn : kInfinity;
      const double t = std::min(t_dual, t_primal);
      if (t == kInfinity) {
        result.status = QpStatus::kInfeasible;
        result.active = num_active_;
        return result;
      }
      for (int i = 0; i < q; ++i) u_[static_cast<size_t>(i)] -= t * r[static_cast<size_t>(i)];
      u_p += t;
      if (t_primal < kInfinity) x.noalias() += t * z;
      if (t_primal <= t_dual) {
        AddActive(d);  // z != 0, so n_p is independent of the active normals
        active_[static_cast<size_t>(q)] = p;
        u_[static_cast<size_t>(q)] = u_p;
        is_active[static_cast<size_t>(p)] = true;
        break;
      }
      is_active[static_cast<size_t>(active_[static_cast<size_t>(leaving)])] = false;
      DropActive(leaving);
      s_p = Slack(p, x);
      if (s_p >= -kViolation) break;  // p is satisfied without entering
    }
  }
  // An active bound holds to rounding; make it hold exactly (a caller may test x <= hi).
  x = x.cwiseMax(lo).cwiseMin(hi);
  for (int i = 0; i < num_active_; ++i) {
    const int k = active_[static_cast<size_t>(i)];
    if (k < m_) row_multiplier_[static_cast<size_t>(k)] = u_[static_cast<size_t>(i)];
  }
  result.active = num_active_;
  return result;
}

}  // namespace pointguard::control
