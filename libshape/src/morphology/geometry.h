// Private to the morphology module: the CGAL-backed geometry (convex hull, minimum-volume
// box; only cgal_geometry.cpp includes CGAL), mesh integrals, and the shape mesher.
#pragma once

#include <array>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::morphology::detail {

using Tri = std::array<int, 3>;

// Convex hull (outward-wound triangles over its own vertex list). Throws std::runtime_error
// for a degenerate (flat) point set.
void convex_hull(const std::vector<Vec3>& points, std::vector<Vec3>& hull_points, std::vector<Tri>& hull_tris);

// Minimum-volume oriented bounding box (CGAL::oriented_bounding_box, fixed random seed so
// results repeat): edge lengths and their directions (columns).
void min_volume_box(const std::vector<Vec3>& points, Vec3& lengths, Mat3& directions);

// Surface and solid integrals of a closed, outward-wound triangle mesh (about the origin).
struct MeshIntegrals {
  double volume = 0, area = 0;
  Vec3 first = Vec3::Zero();   // integral of x dV
  Mat3 second = Mat3::Zero();  // integral of x x^T dV
  Mat3 orientation = Mat3::Zero();  // sum of A_f n_f n_f^T / A
};
MeshIntegrals integrate(const std::vector<Vec3>& points, const std::vector<Tri>& tris);

// Watertight outward surface mesh of a shape: a cube-sphere grid, `n` cells per face edge,
// each vertex projected radially onto F = 1.
void shape_surface_mesh(const PolySuperellipsoid& shape, int n, std::vector<Vec3>& points, std::vector<Tri>& tris);

}  // namespace grains::morphology::detail
