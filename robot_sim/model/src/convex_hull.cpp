#include "pointguard/robot_model/convex_hull.h"

#include <cstdio>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace pointguard::robot_model {

namespace {

// Runs Qhull on the points and hands the result to `use` (volume, vertex list).
template <typename Use>
bool WithHull(std::span<const Eigen::Vector3d> points, Use&& use) {
  if (points.size() < 4) return false;
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const Eigen::Vector3d& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  // Qhull reports degenerate input (coplanar, collinear) on its error stream: silenced, the
  // caller sees volume 0.
  FILE* quiet = std::fopen("/dev/null", "w");
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, quiet);
  char options[] = "qhull Qt";
  const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, options,
                                     nullptr, quiet);
  if (exit_code == 0) use(qh);
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (quiet != nullptr) std::fclose(quiet);
  return exit_code == 0;
}

}  // namespace

double ConvexHullVolume(std::span<const Eigen::Vector3d> points) {
  double volume = 0.0;
  WithHull(points, [&](qhT* qh) {
    qh_getarea(qh, qh->facet_list);
    volume = qh->totvol;
  });
  return volume > 0.0 ? volume : 0.0;
}

std::vector<Eigen::Vector3d> ConvexHullVertices(std::span<const Eigen::Vector3d> points) {
  std::vector<Eigen::Vector3d> out;
  const bool ok = WithHull(points, [&](qhT* qh) {
    for (vertexT* v = qh->vertex_list; v != nullptr && v->next != nullptr; v = v->next) {
      out.push_back(points[static_cast<size_t>(qh_pointid(qh, v->point))]);
    }
  });
  if (!ok || out.empty()) return {points.begin(), points.end()};
  return out;
}

}  // namespace pointguard::robot_model
