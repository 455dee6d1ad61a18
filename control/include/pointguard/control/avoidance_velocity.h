#pragma once
// The collision-avoidance velocity (paper Eq. 2-4).

#include "pointguard/control/pseudo_inverse.h"

namespace pointguard::control {

struct AvoidanceBuffers {
  RowDampedInverse force_inverse;  // J_y# on the avoidance joints (Eq. 2)
  RowDampedInverse null_inverse;   // J_y# over every controlled joint (Eq. 4's projector)
  JointVector correction;
};

// qdot_ca = J_f# F + N_ca xi_t (Eq. 2, 4) for the first `rows` rows of the avoidance Jacobians:
// J (over the controlled joints) and J_f (the same rows on the avoidance joints only), each row
// weighted by `weight` (a row of weight 0 fades out) and pushed apart at the speed F (m/s).
// N_ca xi_t = xi_t - J# J xi_t uses every controlled joint, so that the target motion changes
// no avoided distance to first order, whichever joint it moves.
void AvoidanceVelocity(const AvoidJacobian& J, const AvoidJacobian& J_f, int rows, const AvoidVector& weight,
                       const AvoidVector& F, const JointVector& avoidance, const JointVector& mobility,
                       const JointVector& xi_t, double mu, AvoidanceBuffers& buffers, JointVector& qdot_ca);

}  // namespace pointguard::control
