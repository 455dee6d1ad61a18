#pragma once
// Convex hull volume (Qhull), the reference the capsule fits are measured against.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace pointguard::robot_model {

// m^3. 0 for fewer than 4 points or points in a plane or on a line (a degenerate hull).
double ConvexHullVolume(std::span<const Eigen::Vector3d> points);
// The points that are vertices of the hull (a fit that encloses them encloses all); the input
// itself when the hull is degenerate.
std::vector<Eigen::Vector3d> ConvexHullVertices(std::span<const Eigen::Vector3d> points);

}  // namespace pointguard::robot_model
