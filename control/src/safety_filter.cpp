#include "pointguard/control/safety_filter.h"

#include <algorithm>
#include <cmath>

namespace pointguard::control {
namespace {

constexpr int kMaxSweeps = 200;
constexpr double kTolerance = 1e-9;  // m/s on a row

void Clamp(const JointVector& y, const JointVector& lo, const JointVector& hi, JointVector& x) {
  x = y.cwiseMax(lo).cwiseMin(hi);
}

}  // namespace

SafetyFilterResult FilterVelocity(const JointVector& x_des, const JointVector& w_inv,
                                  const JointVector& lo, const JointVector& hi, const DamperJacobian& G,
                                  const DamperVector& h, JointVector& x_out) {
  SafetyFilterResult result;
  const Eigen::Index n = x_des.size();
  const Eigen::Index m = G.rows();
  JointVector y = x_des;  // unclamped primal, x_des + W^-1 G^T lambda
  Clamp(y, lo, hi, x_out);
  DamperVector lambda = DamperVector::Zero(m);
  auto worst_violation = [&] {
    double worst = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) worst = std::max(worst, h[i] - G.row(i).dot(x_out));
    return worst;
  };
  if (worst_violation() > kTolerance) {
    for (result.iterations = 0; result.iterations < kMaxSweeps; ++result.iterations) {
      for (Eigen::Index i = 0; i < m; ++i) {
        const double residual = h[i] - G.row(i).dot(x_out);
        // Curvature of the dual along lambda_i: only joints not held at a bound respond.
        double curvature = 0.0, all = 0.0;
        for (Eigen::Index j = 0; j < n; ++j) {
          const double c = G(i, j) * G(i, j) * w_inv[j];
          all += c;
          if (y[j] > lo[j] && y[j] < hi[j]) curvature += c;
        }
        if (all <= 1e-18) continue;  // the row cannot be acted on
        if (curvature <= 1e-18) curvature = all;
        const double step = std::max(-lambda[i], residual / curvature);
        if (step == 0.0) continue;
        lambda[i] += step;
        y.noalias() += (step * w_inv.cwiseProduct(G.row(i).transpose()));
        Clamp(y, lo, hi, x_out);
      }
      if (worst_violation() <= kTolerance) break;
    }
    result.converged = worst_violation() <= kTolerance;
    if (!result.converged) {
      // x = 0 satisfies every row with h_i <= 0: scale towards it until all rows hold.
      double alpha = 1.0;
      for (Eigen::Index i = 0; i < m; ++i) {
        const double gx = G.row(i).dot(x_out);
        if (gx < h[i] && gx < 0.0) alpha = std::min(alpha, std::max(0.0, h[i] / gx));
      }
      x_out *= alpha;
      result.scaled = true;
      result.converged = worst_violation() <= kTolerance;
    }
  }
  result.correction = (x_out - x_des).norm();
  result.active = result.correction > 0.0;
  return result;
}

}  // namespace pointguard::control
