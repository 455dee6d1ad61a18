// A URDF collision mesh: read by assimp (the first byte picks the file's extension, which
// picks assimp's importer: STL or OBJ), then fitted. The property checked is the fit's
// promise: every vertex of a mesh that loads lies inside its primitives. PLY and DAE are not
// fuzzed: on malformed files assimp 5.2's PLY reader hangs and its Collada reader spends
// minutes (tests/fuzz/upstream-findings/mesh/), which stops a campaign at the first one.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "fuzz_support.h"
#include "pointguard/robot_model/capsule_fit.h"
#include "pointguard/robot_model/convex_hull.h"
#include "pointguard/robot_model/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace rm = pointguard::robot_model;
  static constexpr std::array<const char*, 2> kExtensions = {".stl", ".obj"};
  const std::size_t format = pointguard::fuzz::Choose(data, size, kExtensions.size());
  const std::filesystem::path path = pointguard::fuzz::ScratchDir() / (std::string("mesh") + kExtensions[format]);
  pointguard::fuzz::WriteFile(path, pointguard::fuzz::Text(data, size));
  rm::Mesh mesh;
  try {
    mesh = rm::LoadMesh(path);
  } catch (const std::exception&) {
    return 0;
  }
  // The fit's search costs O(vertices) per candidate axis and the hull O(v log v): beyond a
  // fingertip's size (about 50 vertices) a fuzzer's mesh only costs time.
  if (mesh.vertices.size() > 200) return 0;
  const rm::Fit fit = rm::FitMesh(mesh.vertices, mesh.triangles, rm::ConvexHullVolume(mesh.vertices));
  double extent = 1.0;
  for (const Eigen::Vector3d& v : mesh.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  if (rm::EnclosedFraction(mesh.vertices, fit.primitives, 1e-9 * extent) < 1.0) {
    std::fprintf(stderr, "mesh fit encloses only part of its %zu vertices\n", mesh.vertices.size());
    std::abort();
  }
  return 0;
}
