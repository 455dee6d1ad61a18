#include "pointguard/robot_model/capsule_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "pointguard/robot_model/convex_hull.h"

namespace pointguard::robot_model {
namespace {

using control::Primitive;
using Eigen::Vector2d;
using Eigen::Vector3d;

double CapsuleVolume(double radius, double length) {
  using std::numbers::pi;
  return pi * radius * radius * length + 4.0 / 3.0 * pi * radius * radius * radius;
}

double CoreDistance(const Primitive& p, const Vector3d& x) {
  if (p.kind == Primitive::Kind::kSphere) return (x - p.a).norm();
  const Vector3d ab = p.b - p.a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((x - p.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (x - (p.a + s * ab)).norm();
}

// Smallest circle through the given boundary points (1, 2 or 3 of them).
struct Circle {
  Vector2d c = Vector2d::Zero();
  double r = -1.0;
  bool Contains(const Vector2d& p) const { return (p - c).norm() <= r * (1.0 + 1e-12) + 1e-15; }
};

Circle CircleFrom(const Vector2d& a, const Vector2d& b) { return {0.5 * (a + b), 0.5 * (a - b).norm()}; }

Circle CircleFrom(const Vector2d& a, const Vector2d& b, const Vector2d& c) {
  const Vector2d ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-18) {  // collinear: the circle on the farthest pair
    Circle best = CircleFrom(a, b);
    for (const Circle& k : {CircleFrom(a, c), CircleFrom(b, c)}) {
      if (k.r > best.r) best = k;
    }
    return best;
  }
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Vector2d centre(a.x() + (ac.y() * ab2 - ab.y() * ac2) / d, a.y() + (ab.x() * ac2 - ac.x() * ab2) / d);
  return {centre, (centre - a).norm()};
}

// Welzl's algorithm, iterative form (points in a fixed pseudo-random order: deterministic).
Circle SmallestEnclosingCircle(std::vector<Vector2d> p) {
  if (p.empty()) return {};
  uint64_t state = 0x9E3779B97F4A7C15ull;
  for (size_t i = p.size() - 1; i > 0; --i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(p[i], p[static_cast<size_t>((state >> 33) % (i + 1))]);
  }
  Circle c{p[0], 0.0};
  for (size_t i = 1; i < p.size(); ++i) {
    if (c.Contains(p[i])) continue;
    c = {p[i], 0.0};
    for (size_t j = 0; j < i; ++j) {
      if (c.Contains(p[j])) continue;
      c = CircleFrom(p[i], p[j]);
      for (size_t k = 0; k < j; ++k) {
        if (!c.Contains(p[k])) c = CircleFrom(p[i], p[j], p[k]);
      }
    }
  }
  return c;
}

std::pair<Vector3d, Vector3d> Perpendiculars(const Vector3d& u) {
  const Vector3d helper = std::abs(u.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d e1 = u.cross(helper).normalized();
  return {e1, u.cross(e1)};
}

// The best capsule about axis direction u: radius at least the projection's enclosing circle,
// caps as tight as every point allows, radius traded for length where that lowers the volume.
struct AxisFit {
  double volume = std::numeric_limits<double>::infinity();
  Primitive primitive;
};

AxisFit FitAboutAxis(std::span<const Vector3d> points, const Vector3d& u_in) {
  const Vector3d u = u_in.normalized();
  const auto [e1, e2] = Perpendiculars(u);
  std::vector<Vector2d> xy(points.size());
  std::vector<double> t(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    xy[i] = {points[i].dot(e1), points[i].dot(e2)};
    t[i] = points[i].dot(u);
  }
  const Circle circle = SmallestEnclosingCircle(xy);
  std::vector<double> rho2(points.size());
  for (size_t i = 0; i < points.size(); ++i) rho2[i] = (xy[i] - circle.c).squaredNorm();
  const double r0 = std::max(circle.r, 1e-9);
  // Caps for radius r: the segment [ta, tb] along u keeps every point within r.
  auto evaluate = [&](double r, double& ta, double& tb) {
    ta = std::numeric_limits<double>::infinity();
    tb = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < points.size(); ++i) {
      const double s = std::sqrt(std::max(r * r - rho2[i], 0.0));
      ta = std::min(ta, t[i] + s);
      tb = std::max(tb, t[i] - s);
    }
    if (ta > tb) ta = tb = 0.5 * (ta + tb);  // a sphere does
    return CapsuleVolume(r, tb - ta);
  };
  double best_r = r0, best_v = std::numeric_limits<double>::infinity();
  double ta = 0.0, tb = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double r = r0 * (1.0 + 0.025 * k);
    const double v = evaluate(r, ta, tb);
    if (v < best_v) best_v = v, best_r = r;
    if (ta == tb) break;  // a sphere already: a larger radius only grows
  }
  // Golden-section refinement between the neighbouring samples.
  double lo = std::max(r0, best_r - 0.025 * r0), hi = best_r + 0.025 * r0;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 30; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (evaluate(a, ta, tb) < evaluate(b, ta, tb)) hi = b; else lo = a;
  }
  const double r_refined = 0.5 * (lo + hi);
  if (evaluate(r_refined, ta, tb) < best_v) best_r = r_refined;
  evaluate(best_r, ta, tb);
  const Vector3d centre = circle.c.x() * e1 + circle.c.y() * e2;
  AxisFit fit;
  fit.primitive.kind = ta == tb ? Primitive::Kind::kSphere : Primitive::Kind::kCapsule;
  fit.primitive.a = centre + ta * u;
  fit.primitive.b = centre + tb * u;
  // Enclosure by construction, whatever the rounding above: grow to the farthest point.
  double radius = best_r;
  for (const Vector3d& p : points) radius = std::max(radius, CoreDistance(fit.primitive, p));
  fit.primitive.radius = radius;
  fit.volume = CapsuleVolume(radius, (fit.primitive.b - fit.primitive.a).norm());
  return fit;
}

Vector3d Rotate(const Vector3d& u, const Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis) * u;
}

// Local search over the axis direction from a start: tilt about two perpendiculars, halving the step.
AxisFit RefineAxis(std::span<const Vector3d> points, const Vector3d& start) {
  Vector3d u = start.normalized();
  AxisFit best = FitAboutAxis(points, u);
  for (double step = 0.2; step > 2e-3; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      const auto [e1, e2] = Perpendiculars(u);
      for (const Vector3d& axis : {e1, e2}) {
        for (const double sign : {1.0, -1.0}) {
          const Vector3d v = Rotate(u, axis, sign * step);
          const AxisFit fit = FitAboutAxis(points, v);
          if (fit.volume < best.volume * (1.0 - 1e-9)) {
            best = fit;
            u = v;
            improved = true;
          }
        }
      }
    }
  }
  return best;
}

// Points of a mesh in the slab t in [t0, t1] along u: its vertices there and every crossing of
// a triangle edge with the two planes, so that the convex hull of the result contains the part
// of each triangle (and of the solid) inside the slab.
std::vector<Vector3d> SlabPoints(std::span<const Vector3d> vertices, std::span<const std::array<int, 3>> triangles,
                                 const Vector3d& u, double t0, double t1) {
  std::vector<Vector3d> out;
  for (const Vector3d& v : vertices) {
    const double t = v.dot(u);
    if (t >= t0 && t <= t1) out.push_back(v);
  }
  for (const auto& tri : triangles) {
    for (int e = 0; e < 3; ++e) {
      const Vector3d& p = vertices[static_cast<size_t>(tri[static_cast<size_t>(e)])];
      const Vector3d& q = vertices[static_cast<size_t>(tri[static_cast<size_t>((e + 1) % 3)])];
      const double tp = p.dot(u), tq = q.dot(u);
      for (const double plane : {t0, t1}) {
        if ((tp - plane) * (tq - plane) < 0.0) out.push_back(p + (plane - tp) / (tq - tp) * (q - p));
      }
    }
  }
  return out;
}

}  // namespace

double PrimitiveVolume(const Primitive& p) {
  return p.kind == Primitive::Kind::kSphere ? CapsuleVolume(p.radius, 0.0) : CapsuleVolume(p.radius, (p.b - p.a).norm());
}

double UnionVolume(std::span<const Primitive> primitives) {
  if (primitives.empty()) return 0.0;
  if (primitives.size() == 1) return PrimitiveVolume(primitives[0]);
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity());
  Vector3d hi = -lo;
  for (const Primitive& p : primitives) {
    lo = lo.cwiseMin(p.a.cwiseMin(p.b) - Vector3d::Constant(p.radius));
    hi = hi.cwiseMax(p.a.cwiseMax(p.b) + Vector3d::Constant(p.radius));
  }
  const double h = (hi - lo).maxCoeff() / 64.0;
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>().max(1);
  long inside = 0;
  for (int i = 0; i < n.x(); ++i) {
    for (int j = 0; j < n.y(); ++j) {
      for (int k = 0; k < n.z(); ++k) {
        const Vector3d x = lo + h * Vector3d(i + 0.5, j + 0.5, k + 0.5);
        for (const Primitive& p : primitives) {
          if (CoreDistance(p, x) <= p.radius) {
            ++inside;
            break;
          }
        }
      }
    }
  }
  return static_cast<double>(inside) * h * h * h;
}

double EnclosedFraction(std::span<const Vector3d> points, std::span<const Primitive> primitives, double tolerance) {
  if (points.empty()) return 1.0;
  size_t inside = 0;
  for (const Vector3d& x : points) {
    for (const Primitive& p : primitives) {
      if (CoreDistance(p, x) <= p.radius + tolerance) {
        ++inside;
        break;
      }
    }
  }
  return static_cast<double>(inside) / static_cast<double>(points.size());
}

Fit FitPoints(std::span<const Vector3d> all_points) {
  Fit fit;
  if (all_points.empty()) return fit;
  // Only the hull's vertices can be the farthest from a convex primitive.
  const std::vector<Vector3d> hull = all_points.size() > 32 ? ConvexHullVertices(all_points)
                                                            : std::vector<Vector3d>(all_points.begin(), all_points.end());
  const std::span<const Vector3d> points(hull);
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vector3d& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Start from the principal axes and the frame's axes; refine the two most promising.
  std::vector<Vector3d> starts = {eig.eigenvectors().col(2), eig.eigenvectors().col(1), eig.eigenvectors().col(0),
                                  Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()};
  std::vector<std::pair<double, Vector3d>> ranked;
  for (const Vector3d& s : starts) ranked.emplace_back(FitAboutAxis(points, s).volume, s);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  AxisFit best;
  for (size_t i = 0; i < std::min<size_t>(2, ranked.size()); ++i) {
    const AxisFit f = RefineAxis(points, ranked[i].second);
    if (f.volume < best.volume) best = f;
  }
  fit.primitives = {best.primitive};
  fit.volume = best.volume;
  return fit;
}

Fit FitMesh(std::span<const Vector3d> vertices, std::span<const std::array<int, 3>> triangles, double hull_volume,
            const FitOptions& options) {
  Fit best = FitPoints(vertices);
  if (triangles.empty() || hull_volume <= 0.0 || best.volume < options.split_ratio * hull_volume ||
      best.volume - hull_volume < options.min_split_excess) {
    return best;
  }
  // Cut along the capsule's axis or along a principal axis of the mesh, whichever does best
  // (a torso is best cut into horizontal slabs, whatever its longest axis).
  const Primitive single = best.primitives[0];
  std::vector<Vector3d> directions;
  if (single.kind == Primitive::Kind::kCapsule) directions.push_back((single.b - single.a).normalized());
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& v : vertices) mean += v;
  mean /= static_cast<double>(vertices.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vector3d& v : vertices) cov += (v - mean) * (v - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  for (int k = 2; k >= 0; --k) directions.push_back(eig.eigenvectors().col(k));
  const double single_volume = best.volume;
  for (const Vector3d& u : directions) {
    double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
    for (const Vector3d& v : vertices) {
      tmin = std::min(tmin, v.dot(u));
      tmax = std::max(tmax, v.dot(u));
    }
    for (int pieces = 2; pieces <= options.max_pieces; ++pieces) {
      Fit split;
      for (int k = 0; k < pieces; ++k) {
        const double t0 = tmin + (tmax - tmin) * k / pieces;
        const double t1 = k + 1 == pieces ? tmax : tmin + (tmax - tmin) * (k + 1) / pieces;
        const std::vector<Vector3d> slab = SlabPoints(vertices, triangles, u, t0, t1);
        if (slab.empty()) continue;
        const Fit piece = FitPoints(slab);
        split.primitives.insert(split.primitives.end(), piece.primitives.begin(), piece.primitives.end());
      }
      split.volume = UnionVolume(split.primitives);
      if (split.volume < (1.0 - options.split_gain) * single_volume && split.volume < best.volume) best = split;
    }
  }
  return best;
}

Fit FitBox(const Vector3d& size) {
  std::vector<Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back(0.5 * size.x() * ((i & 1) ? 1 : -1), 0.5 * size.y() * ((i & 2) ? 1 : -1),
                         0.5 * size.z() * ((i & 4) ? 1 : -1));
  }
  // The box is the convex hull of its corners: enclosing them encloses it. Its own axes are
  // among the starts, and for a box the best axis is one of them.
  Fit best;
  best.volume = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const Vector3d axis = Vector3d::Unit(k);
    const AxisFit f = FitAboutAxis(corners, axis);
    if (f.volume < best.volume) best = {{f.primitive}, f.volume};
  }
  return best;
}

Fit FitCylinder(double radius, double length) {
  // Coaxial: segment +-h along z with h = L/2 - sqrt(r^2 - R^2) keeps both rims within r;
  // h = 0 is the enclosing sphere. The volume is scanned over r in [R, sqrt(R^2 + L^2/4)].
  const double r_sphere = std::sqrt(radius * radius + 0.25 * length * length);
  double best_r = r_sphere, best_v = CapsuleVolume(r_sphere, 0.0);
  for (int k = 0; k <= 400; ++k) {
    const double r = radius + (r_sphere - radius) * k / 400.0;
    const double h = std::max(0.5 * length - std::sqrt(std::max(r * r - radius * radius, 0.0)), 0.0);
    const double v = CapsuleVolume(r, 2.0 * h);
    if (v < best_v) best_v = v, best_r = r;
  }
  const double h = std::max(0.5 * length - std::sqrt(std::max(best_r * best_r - radius * radius, 0.0)), 0.0);
  Primitive p;
  p.kind = h > 0.0 ? Primitive::Kind::kCapsule : Primitive::Kind::kSphere;
  p.a = Vector3d(0, 0, -h);
  p.b = Vector3d(0, 0, h);
  // Rounding guard: the rim point at the far end is exactly at best_r in exact arithmetic.
  p.radius = std::max(best_r, std::sqrt(radius * radius + (0.5 * length - h) * (0.5 * length - h))) * (1.0 + 1e-12);
  return {{p}, CapsuleVolume(p.radius, 2.0 * h)};
}

}  // namespace pointguard::robot_model
