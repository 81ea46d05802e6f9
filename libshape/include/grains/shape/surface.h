// Surface area of a poly-superellipsoid by numerical quadrature.
//
// Method. The surface is parameterised by the cube map: a point q of the unit cube's
// surface goes to u = q / F1(q)^(e2/2) on the UNIT superellipsoid (F1: all radii 1), then to
// x = D u with D = diag of the octant's radii. Per octant and cube face (q = (1, s, t) and
// permutations, s, t in [0, 1]) the area element is exactly
//     dA = (e2/2) F1(q)^(-e2-1) |(r_y r_z dF1/dx, r_x r_z dF1/dy, r_x r_y dF1/dz)| ds dt
// (derivation in docs/shape.md). The integrand is bounded on every face (F1 >= 1 there);
// it is analytic inside, with algebraic singularities only on the face's edges. The
// blocky (e -> 0) rounding zones sit at the cube edges and the sharp (e -> 2) ridges at the
// axis planes: all on the boundary of [0,1]^2, which is where tanh-sinh (double-
// exponential) quadrature puts its nodes and where it tolerates singularities. A tensor
// tanh-sinh rule with step h = 2^-k is refined level by level (nested nodes, each level
// evaluates only its new nodes) until two successive levels differ by <= rel_tol.
//
// Accuracy. The returned error_estimate is |I_k - I_(k-1)|; tanh-sinh's error at level k is
// far below that (it roughly squares per level), so the estimate is conservative. Tested:
// sphere, ellipsoids (exact elliptic-integral area), poly-ellipsoids (exact octant sums) to
// <= 1e-10 relative; box-like e = 0.05 and octahedron-like e = 1.95 converge to the
// requested 1e-10 within the default level budget.
#pragma once

#include <cstdint>

#include "grains/shape/poly_superellipsoid.h"

namespace grains {

struct SurfaceAreaOptions {
  double rel_tol = 1e-10;
  int max_level = 8;   // h = 2^-8: ~1800^2 nodes per face; beyond it the estimate is reported
};

struct SurfaceArea {
  double area = 0;
  double error_estimate = 0;  // |I_k - I_(k-1)| at the last level (absolute)
  int level = 0;
  std::uint64_t evaluations = 0;
  bool converged = false;     // error_estimate <= rel_tol * area
};

SurfaceArea surface_area_estimate(const PolySuperellipsoid& shape, const SurfaceAreaOptions& options = {});
double surface_area(const PolySuperellipsoid& shape);

// Cube-map surface point: the surface point for a cube point q (any signs; max |q_i| is
// usually 1). Continuous and one-to-one from the cube's surface onto the shape's surface;
// the same map the mesh and the quadrature use.
Vec3 cube_map_point(const PolySuperellipsoid& shape, const Vec3& q);

}  // namespace grains
