// Convex hull and minimum-volume oriented bounding box through CGAL. The only morphology
// file that includes CGAL (its headers cost tens of seconds and ~1.7 GB per TU).
//
// CGAL::oriented_bounding_box needs CGAL's Eigen support for its default traits. CGAL's CMake
// offers that as the CGAL::Eigen3_support target, whose whole effect is this definition plus
// the Eigen include path (which grains_shape already provides publicly); defining it here keeps
// the switch next to its only user.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED 1
#endif

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/optimal_bounding_box.h>

#include "geometry.h"

namespace grains::morphology::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

std::vector<Point> to_cgal(const std::vector<Vec3>& pts) {
  std::vector<Point> out;
  out.reserve(pts.size());
  for (const Vec3& p : pts) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

}  // namespace

void convex_hull(const std::vector<Vec3>& points, std::vector<Vec3>& hull_points, std::vector<Tri>& hull_tris) {
  const std::vector<Point> pts = to_cgal(points);
  SurfaceMesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  hull_points.clear();
  hull_tris.clear();
  if (hull.number_of_faces() < 4) throw std::runtime_error("convex hull is degenerate (points are coplanar)");
  std::unordered_map<std::size_t, int> index;
  for (auto v : hull.vertices()) {
    index[static_cast<std::size_t>(v)] = static_cast<int>(hull_points.size());
    const Point& p = hull.point(v);
    hull_points.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : hull.faces()) {
    Tri t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      if (k < 3) t[k] = index[static_cast<std::size_t>(v)];
      ++k;
    }
    // convex_hull_3 into a face graph yields triangles; anything else would be a CGAL change.
    if (k != 3) throw std::runtime_error("convex hull face is not a triangle");
    hull_tris.push_back(t);
  }
  // Canonical order of vertices and faces. CGAL's hull may visit them in an order that depends
  // on its (thread-local) random state, which changes the summation order of every integral in
  // the last bits: a batch described on 1 or 8 threads would then differ. Sorted, the same
  // points give bit-identical descriptors whatever ran before them on the thread.
  std::vector<int> order(hull_points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto less = [](const Vec3& a, const Vec3& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() != b.y() ? a.y() < b.y() : a.z() < b.z();
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return less(hull_points[a], hull_points[b]); });
  std::vector<int> rank(order.size());
  std::vector<Vec3> sorted(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = static_cast<int>(i);
    sorted[i] = hull_points[order[i]];
  }
  hull_points = std::move(sorted);
  for (Tri& t : hull_tris) {
    for (int& v : t) v = rank[v];
    // Rotate (keeping the winding) so that the smallest index comes first.
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  }
  std::sort(hull_tris.begin(), hull_tris.end());
}

void min_volume_box(const std::vector<Vec3>& points, Vec3& lengths, Mat3& directions) {
  const std::vector<Point> pts = to_cgal(points);
  K::Aff_transformation_3 rot;
  // A fixed seed: the optimiser is a randomised search, and the same input must give the same
  // descriptors (a report, a regression test) on every run.
  CGAL::oriented_bounding_box(pts, rot, CGAL::parameters::random_seed(0));
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = CGAL::to_double(rot.m(i, j));
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& p : points) {
    const Vec3 q = R * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  lengths = hi - lo;
  // The box's axes in the scan frame are the rows of the rotation that aligns it.
  directions = R.transpose();
}

}  // namespace grains::morphology::detail
