#pragma once
// The collision gradient of the whole-body motion (paper Eq. 13), signed to increase d.

#include <Eigen/Core>

#include "pointguard/control/pseudo_inverse.h"

namespace pointguard::control {

// One pair's relative normal Jacobian J_y (paper Eq. 2) restricted to the avoidance joints.
using AvoidRow = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxJoints>;

// xi_ca += alpha_ca (d_safe - d) J_y#, J_y# = W^-1 J_y^T / (J_y W^-1 J_y^T + mu^2), for a pair
// closer than d_safe (nothing otherwise). The paper prints a minus sign; with J_y along the
// normal from the other segment to the limb, the plus sign is the one that pushes them apart.
void AddCollisionGradient(const AvoidRow& J_y, double d, double d_safe, double alpha_ca, double mu,
                          const JointVector& avoid_mobility, JointVector& xi_ca);

}  // namespace pointguard::control
