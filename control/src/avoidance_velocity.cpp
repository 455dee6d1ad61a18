#include "pointguard/control/avoidance_velocity.h"

namespace pointguard::control {

void AvoidanceVelocity(const AvoidJacobian& J, const AvoidJacobian& J_f, int rows, const AvoidVector& weight,
                       const AvoidVector& F, const JointVector& avoidance, const JointVector& mobility,
                       const JointVector& xi_t, double mu, AvoidanceBuffers& buffers, JointVector& qdot_ca) {
  buffers.force_inverse.Compute(J_f.topRows(rows), avoidance, weight, mu);
  buffers.force_inverse.Apply(F, qdot_ca);
  buffers.null_inverse.Compute(J.topRows(rows), mobility, weight, mu);
  const AvoidVector Jxi = J.topRows(rows) * xi_t;
  buffers.correction.resize(xi_t.size());
  buffers.null_inverse.Apply(Jxi, buffers.correction);
  qdot_ca += xi_t - buffers.correction;
}

}  // namespace pointguard::control
