#pragma once
// The safeguard the project adds after the paper's blend (docs/controller.md): the smallest
// change of the blended joint velocity that keeps every near pair from closing faster than a
// velocity damper allows and every joint inside its position and velocity limits.
//
//   minimise   1/2 sum_j (x_j - x_des_j)^2 / w_inv_j
//   subject to lo <= x <= hi                       (velocity limits, joint-limit dampers)
//              g_i . x >= h_i   for each near pair (d-dot >= -xi (d - d_s) / (d_a - d_s))
//
// Why it is needed: Eq. 1 pushes only the closest pair apart (paper mode), the nullspace
// terms change other distances to first order, joints that collision avoidance may not use
// (head, torso) still move, and clamping a velocity limit afterwards changes the direction of
// motion. The damper bounds the approach speed of every pair so that d decays at most
// exponentially towards d_s > 0 and never crosses it in continuous time.
//
// x = 0 satisfies every constraint when all d_i >= d_s and q is inside its limits, so the
// problem always has a solution in the situations the controller keeps itself in.
//
// Solved by dual coordinate ascent (Hildreth's method) with the box handled exactly in the
// primal, x(lambda) = clamp(x_des + W^-1 G^T lambda, lo, hi): cheap for the handful of rows
// that are ever active, and no allocation. If it does not converge within the
// iteration budget, x is scaled towards 0 until every row holds (exact while all h_i <= 0).

#include <Eigen/Core>

#include "pointguard/control/pseudo_inverse.h"

namespace pointguard::control {

struct SafetyFilterResult {
  bool active = false;      // some row or bound changed x_des
  bool converged = true;    // every row holds to within the tolerance
  bool scaled = false;      // the fallback scaling was used
  int iterations = 0;
  double correction = 0.0;  // |x - x_des|, rad/s (mixed units)
};

// G: m x n rows g_i, h: m bounds. lo <= hi element-wise. x_out gets the filtered velocity.
SafetyFilterResult FilterVelocity(const JointVector& x_des, const JointVector& w_inv,
                                  const JointVector& lo, const JointVector& hi, const DamperJacobian& G,
                                  const DamperVector& h, JointVector& x_out);

}  // namespace pointguard::control
