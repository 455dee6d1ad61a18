#include "pointguard/control/collision_gradient.h"

namespace pointguard::control {

void AddCollisionGradient(const AvoidRow& J_y, double d, double d_safe, double alpha_ca, double mu,
                          const JointVector& avoid_mobility, JointVector& xi_ca) {
  if (!(d < d_safe)) return;
  const double JWJ = J_y.cwiseProduct(J_y).dot(avoid_mobility.transpose());
  xi_ca += (alpha_ca * (d_safe - d) / (JWJ + mu * mu)) * avoid_mobility.cwiseProduct(J_y.transpose());
}

}  // namespace pointguard::control
