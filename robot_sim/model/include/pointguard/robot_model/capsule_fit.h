#pragma once
// Enclosing spheres and capsules for collision geometry (docs/robot-model.md, "Capsule fitting").
//
// Every fit ENCLOSES its input: each vertex (and, for a mesh, each triangle: the split fits
// clip triangles at the cuts) lies within a primitive's radius. Cylinders and boxes are fitted
// from their exact shape; meshes by a minimum-volume search over axis directions (the principal
// axes, then a local refinement), with the smallest enclosing circle of the projection as the
// radius and the tightest caps, trading radius for length.

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "pointguard/control/distance.h"

namespace pointguard::robot_model {

struct FitOptions {
  // A mesh whose single capsule is this many times its hull's volume is split along its axis
  // (or a principal axis) into up to max_pieces capsules, when that lowers the enclosing volume
  // by at least split_gain.
  double split_ratio = 1.8;
  double split_gain = 0.2;
  int max_pieces = 3;
  // m^3: a part whose single capsule wastes less than this (a fingertip) is not split, as
  // more primitives cost the controller more than the few cm^3 they save.
  double min_split_excess = 2e-4;
};

struct Fit {
  std::vector<control::Primitive> primitives;  // in the frame of the input points
  double volume = 0.0;  // m^3, of the union of the primitives
};

// The smallest-volume enclosing capsule (or sphere, when that is smaller) the search finds.
Fit FitPoints(std::span<const Eigen::Vector3d> points);
// A mesh: FitPoints, split along the capsule's axis where one capsule is far too fat.
Fit FitMesh(std::span<const Eigen::Vector3d> vertices, std::span<const std::array<int, 3>> triangles,
            double hull_volume, const FitOptions& options = {});
// Exact fits in the shape's own frame: a box centred at the origin with side lengths `size`;
// a cylinder along z centred at the origin.
Fit FitBox(const Eigen::Vector3d& size);
Fit FitCylinder(double radius, double length);

// Fraction of points within some primitive (distance to its core <= radius + tolerance).
double EnclosedFraction(std::span<const Eigen::Vector3d> points, std::span<const control::Primitive> primitives,
                        double tolerance = 1e-9);
double PrimitiveVolume(const control::Primitive& p);
// Volume of the union of primitives: exact for one, a deterministic estimate for several
// (cell centres of a 64-cell grid along the longest side; a few per cent).
double UnionVolume(std::span<const control::Primitive> primitives);

}  // namespace pointguard::robot_model
