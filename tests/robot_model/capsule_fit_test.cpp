// Fits enclose their geometry (every vertex, verified independently of the fitter's own
// report) and stay tight (volume ratio to the convex hull within bounds).
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "pointguard/robot_model/capsule_fit.h"
#include "pointguard/robot_model/convex_hull.h"
#include "pointguard/robot_model/mesh.h"
#include "support/scratch_dir.h"
#include "talos_fixture.h"

namespace pointguard::robot_model {
namespace {

using control::Primitive;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

double CoreDistance(const Primitive& p, const Vector3d& x) {
  const Vector3d ab = p.b - p.a;
  const double s = ab.squaredNorm() > 0 ? std::clamp((x - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - (p.a + s * ab)).norm();
}

// Largest excess of any point over the primitives (<= 0: all enclosed).
double WorstExcess(const std::vector<Vector3d>& points, const std::vector<Primitive>& primitives) {
  double worst = -1.0;
  for (const Vector3d& x : points) {
    double best = 1e9;
    for (const Primitive& p : primitives) best = std::min(best, CoreDistance(p, x) - p.radius);
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(CapsuleFit, EveryTalosMeshFitEnclosesAllItsVerticesAndIsTight) {
  const ImportedRobot& talos = testing::Talos();
  int meshes = 0;
  for (const ElementFit& fit : talos.report.fits) {
    EXPECT_EQ(fit.enclosed_fraction, 1.0) << fit.link;
    if (fit.source != "mesh") continue;
    ++meshes;
    // Independently: reload the mesh, scale it, fit it again and check every vertex.
    Mesh mesh = LoadMesh(fit.mesh);
    for (Vector3d& v : mesh.vertices) v = v.cwiseProduct(fit.scale);
    const double hull = ConvexHullVolume(mesh.vertices);
    const Fit again = FitMesh(mesh.vertices, mesh.triangles, hull);
    EXPECT_LE(WorstExcess(mesh.vertices, again.primitives), 1e-12) << fit.link;
    EXPECT_EQ(fit.vertices, mesh.vertices.size()) << fit.link;
    // An enclosing union can only be larger than the hull (the grid estimate of a split
    // union errs by under 3 %); a capsule more than 3x its hull would be a poor fit.
    EXPECT_GT(fit.volume_ratio, 0.97) << fit.link;
    EXPECT_LT(fit.volume_ratio, 3.0) << fit.link;
  }
  EXPECT_EQ(meshes, 47);  // TALOS: 52 collision elements, 4 of them wrist cylinders and 1 a box
}

TEST(CapsuleFit, BoxCornersAreEnclosedExactly) {
  for (const Vector3d& size : {Vector3d(0.04, 0.185, 0.03), Vector3d(0.1, 0.1, 0.1), Vector3d(0.3, 0.05, 0.2)}) {
    const Fit fit = FitBox(size);
    std::vector<Vector3d> corners;
    for (int i = 0; i < 8; ++i) {
      corners.emplace_back(0.5 * size.x() * ((i & 1) ? 1 : -1), 0.5 * size.y() * ((i & 2) ? 1 : -1), 0.5 * size.z() * ((i & 4) ? 1 : -1));
    }
    EXPECT_LE(WorstExcess(corners, fit.primitives), 1e-12);
    EXPECT_GT(fit.volume, size.prod());
  }
  // A cube: a short capsule along an edge direction beats the circumscribed sphere
  // (0.00264 against 0.00272 m^3 for a 0.1 m cube), and the fit finds it.
  const Fit cube = FitBox(Vector3d(0.1, 0.1, 0.1));
  ASSERT_EQ(cube.primitives.size(), 1u);
  EXPECT_LT(cube.volume, 4.0 / 3.0 * kPi * std::pow(0.05 * std::sqrt(3.0), 3));
  EXPECT_NEAR(cube.volume, PrimitiveVolume(cube.primitives[0]), 1e-15);
}

TEST(CapsuleFit, CylinderRimsAreEnclosedAndLongCylindersStayCoaxialCapsules) {
  for (const auto& [radius, length] : {std::pair{0.0225, 0.0157}, std::pair{0.05, 0.4}, std::pair{0.1, 0.1}}) {
    const Fit fit = FitCylinder(radius, length);
    std::vector<Vector3d> rim;
    for (int k = 0; k < 360; ++k) {
      const double a = 2 * kPi * k / 360;
      for (const double z : {-0.5 * length, 0.5 * length}) rim.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
    EXPECT_LE(WorstExcess(rim, fit.primitives), 1e-12) << radius << " x " << length;
  }
  const Fit flat = FitCylinder(0.0225, 0.0157);  // TALOS's wrist force sensor: a sphere does best
  EXPECT_EQ(flat.primitives[0].kind, Primitive::Kind::kSphere);
  const Fit rod = FitCylinder(0.05, 0.4);
  EXPECT_EQ(rod.primitives[0].kind, Primitive::Kind::kCapsule);
  EXPECT_NEAR(rod.primitives[0].radius, 0.05, 0.01);
}

TEST(CapsuleFit, RandomPointCloudsAreAlwaysEnclosed) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Vector3d> points;
    const Vector3d stretch(0.3, 0.1 + 0.01 * trial, 0.05);
    for (int i = 0; i < 300; ++i) points.push_back(Vector3d(n(rng), n(rng), n(rng)).cwiseProduct(stretch));
    const Fit fit = FitPoints(points);
    EXPECT_LE(WorstExcess(points, fit.primitives), 1e-12) << "trial " << trial;
    EXPECT_DOUBLE_EQ(EnclosedFraction(points, fit.primitives), 1.0);
  }
}

TEST(CapsuleFit, AnElongatedLShapeIsSplitAndStillEnclosesEveryTriangle) {
  // An L of two 0.4 x 0.05 x 0.05 bars: one capsule is far too fat, two or three do better.
  std::vector<Vector3d> v;
  std::vector<std::array<int, 3>> t;
  auto box = [&](const Vector3d& lo, const Vector3d& hi) {
    const int o = static_cast<int>(v.size());
    for (int i = 0; i < 8; ++i) v.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    const int faces[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                              {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
    for (const auto& f : faces) t.push_back({o + f[0], o + f[1], o + f[2]});
  };
  box({0, 0, 0}, {0.4, 0.05, 0.05});
  box({0, 0, 0}, {0.05, 0.4, 0.05});
  const double hull = ConvexHullVolume(v);
  const Fit single = FitPoints(v);
  const Fit split = FitMesh(v, t, hull);
  EXPECT_GT(split.primitives.size(), 1u);
  EXPECT_LT(split.volume, 0.8 * single.volume);
  // Every point of every triangle, sampled, lies inside the union.
  std::vector<Vector3d> samples;
  for (const auto& tri : t) {
    for (int a = 0; a <= 10; ++a) {
      for (int b = 0; a + b <= 10; ++b) {
        samples.push_back(v[tri[0]] + (v[tri[1]] - v[tri[0]]) * a / 10.0 + (v[tri[2]] - v[tri[0]]) * b / 10.0);
      }
    }
  }
  EXPECT_LE(WorstExcess(samples, split.primitives), 1e-9);
}

TEST(ConvexHull, VolumeOfACubeAndOfDegenerateInput) {
  std::vector<Vector3d> cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.emplace_back(0.5, 0.5, 0.5);  // an interior point changes nothing
  EXPECT_NEAR(ConvexHullVolume(cube), 1.0, 1e-12);
  const std::vector<Vector3d> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_EQ(ConvexHullVolume(flat), 0.0);
}

TEST(Mesh, AMissingOrEmptyMeshNamesTheFile) {
  pointguard::testing::ScratchDir dir;
  try {
    LoadMesh(dir / "none.stl");
    FAIL() << "expected MeshError";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("none.stl"), std::string::npos) << e.what();
  }
  const auto empty = dir.Write("empty.obj", "# nothing\n");
  try {
    LoadMesh(empty);
    FAIL() << "expected MeshError";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("empty.obj"), std::string::npos) << e.what();
  }
}

// A vertex assimp reads as inf or NaN would make every fit and distance after it meaningless.
TEST(Mesh, ANonFiniteVertexIsAnErrorNamingTheVertex) {
  pointguard::testing::ScratchDir dir;
  const auto file = dir.Write("spike.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n");
  try {
    LoadMesh(file);
    FAIL() << "expected MeshError";
  } catch (const MeshError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("spike.obj"), std::string::npos) << what;
    EXPECT_NE(what.find("vertex 2 is not finite"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pointguard::robot_model
