#pragma once
// Small pieces of rigid-body algebra that several files of perception/ use (internal).
#include <Eigen/Core>

namespace pointguard::perception::internal {

// The cross-product matrix of w: Hat(w) * v == w.cross(v).
inline Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return W;
}

}  // namespace pointguard::perception::internal
