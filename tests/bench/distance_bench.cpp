// Capsule-capsule (and sphere-capsule) signed distance with witness points: ours against FCL
// 0.7's fcl::distance on the same random pairs, in one run. Goal: ours at least 3x faster.
// FCL gets its natural input (shapes built once, a pose per shape) and computes nearest
// points, as ours does; enable_signed_distance stays off, which keeps FCL on its analytic
// capsule path (on, it takes the slower GJK path).
#include <random>
#include <vector>

#include "control_bench_reporter.h"
#include "pointguard/control/distance.h"

#ifdef POINTGUARD_HAVE_FCL
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#endif

namespace {

using pointguard::control::Capsule;
using pointguard::control::RotationFromZ;
using pointguard::control::Sphere;
using Eigen::Vector3d;

constexpr int kPairs = 4096;

// Random shapes in a 1 m box, radii 5 mm to 12 cm: mostly separated, some overlapping, as in
// the differential test.
struct Shapes {
  std::vector<Capsule> a, b;
  std::vector<Sphere> s;
  Shapes() {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> coordinate(-0.5, 0.5), radius(0.005, 0.12);
    auto point = [&] { return Vector3d(coordinate(rng), coordinate(rng), coordinate(rng)); };
    for (int i = 0; i < kPairs; ++i) {
      a.push_back({point(), point(), radius(rng)});
      b.push_back({point(), point(), radius(rng)});
      s.push_back({point(), radius(rng)});
    }
  }
};
const Shapes& TheShapes() {
  static const Shapes shapes;
  return shapes;
}

void BM_CapsuleDistance_Ours(benchmark::State& state) {
  const Shapes& shapes = TheShapes();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pointguard::control::CapsuleCapsuleDistance(shapes.a[i], shapes.b[i]));
    i = (i + 1) % kPairs;
  }
}
BENCHMARK(BM_CapsuleDistance_Ours);

void BM_SphereCapsuleDistance_Ours(benchmark::State& state) {
  const Shapes& shapes = TheShapes();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pointguard::control::SphereCapsuleDistance(shapes.s[i], shapes.b[i]));
    i = (i + 1) % kPairs;
  }
}
BENCHMARK(BM_SphereCapsuleDistance_Ours);

#ifdef POINTGUARD_HAVE_FCL
struct FclShapes {
  std::vector<fcl::Capsuled> a, b;
  std::vector<fcl::Sphered> s;
  std::vector<fcl::Transform3d> X_a, X_b, X_s;
  FclShapes() {
    const Shapes& shapes = TheShapes();
    auto frame = [](const Capsule& c) {
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = 0.5 * (c.a + c.b);
      X.linear() = RotationFromZ(c.b - c.a);
      return X;
    };
    for (int i = 0; i < kPairs; ++i) {
      a.emplace_back(shapes.a[i].radius, (shapes.a[i].b - shapes.a[i].a).norm());
      b.emplace_back(shapes.b[i].radius, (shapes.b[i].b - shapes.b[i].a).norm());
      s.emplace_back(shapes.s[i].radius);
      X_a.push_back(frame(shapes.a[i]));
      X_b.push_back(frame(shapes.b[i]));
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = shapes.s[i].center;
      X_s.push_back(X);
    }
  }
};
const FclShapes& TheFclShapes() {
  static const FclShapes shapes;
  return shapes;
}

fcl::DistanceRequestd Request() {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.enable_signed_distance = false;
  return request;
}

void BM_CapsuleDistance_Fcl(benchmark::State& state) {
  const FclShapes& shapes = TheFclShapes();
  const fcl::DistanceRequestd request = Request();
  size_t i = 0;
  for (auto _ : state) {
    fcl::DistanceResultd result;
    fcl::distance(&shapes.a[i], shapes.X_a[i], &shapes.b[i], shapes.X_b[i], request, result);
    benchmark::DoNotOptimize(result.min_distance);
    i = (i + 1) % kPairs;
  }
}
BENCHMARK(BM_CapsuleDistance_Fcl);

void BM_SphereCapsuleDistance_Fcl(benchmark::State& state) {
  const FclShapes& shapes = TheFclShapes();
  const fcl::DistanceRequestd request = Request();
  size_t i = 0;
  for (auto _ : state) {
    fcl::DistanceResultd result;
    fcl::distance(&shapes.s[i], shapes.X_s[i], &shapes.b[i], shapes.X_b[i], request, result);
    benchmark::DoNotOptimize(result.min_distance);
    i = (i + 1) % kPairs;
  }
}
BENCHMARK(BM_SphereCapsuleDistance_Fcl);
#endif

}  // namespace

int main(int argc, char** argv) {
  TheShapes();
#ifdef POINTGUARD_HAVE_FCL
  TheFclShapes();
#endif
  return pointguard::bench::RunWithSummary(argc, argv, [](const pointguard::bench::MedianCollector& c) {
    for (const char* kind : {"CapsuleDistance", "SphereCapsuleDistance"}) {
      const double ours = c.MedianNs(std::string("BM_") + kind + "_Ours");
      const double fcl = c.MedianNs(std::string("BM_") + kind + "_Fcl");
      std::printf("%-22s per pair, median: ours %6.1f ns, FCL %6.1f ns, FCL/ours = %.1fx%s\n", kind, ours, fcl,
                  fcl / ours, std::string(kind) == "CapsuleDistance" ? (fcl / ours >= 3.0 ? "  (goal >= 3x: met)" : "  (goal >= 3x: NOT met)") : "");
    }
  });
}
