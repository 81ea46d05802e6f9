// Exact bounds of a poly-superellipsoid.
//
// AABB: the support function gives the extreme point along each of +-x, +-y, +-z of the
// rotated shape, so the box is exact (tight) for any orientation: six support calls.
//
// Bounding radius: R = max over surface points x of |x - c|. For a convex body this is
//   R = max over unit u of h_c(u),   h_c(u) = u . (S(u) - c)
// (swap the two maxima in max_x max_u u.(x - c)). Directions are organised as cells of a
// cube map (each face of the cube split into squares, projected onto the sphere). If the
// true maximiser u* lies in a cell with centre direction u_i and angular covering radius
// g_i (largest angle from u_i to the cell's corners), then
//   R cos g_i = |x* - c| cos g_i <= u_i . (x* - c) <= h_c(u_i),   so   R <= h_c(u_i) / cos g_i.
// Branch and bound over cells (refining the cell with the largest bound, discarding cells
// whose bound is below the best actual distance found) therefore returns an upper bound
// that is RIGOROUS up to floating-point rounding, which a final relative margin of 1e-12
// covers. It is never below the true radius; it exceeds it by at most rel_tol (when the
// evaluation budget suffices; otherwise by the reported gap, still an upper bound).
#pragma once

#include <cstdint>

#include "grains/shape/posed_shape.h"

namespace grains {

struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  Vec3 size() const { return max - min; }
  bool contains(const Vec3& p, double tol = 0) const {
    return (p.array() >= min.array() - tol).all() && (p.array() <= max.array() + tol).all();
  }
};

// Tight box of the points R (x - origin), x on the shape (shape frame, geometric-centre
// origin). With R = I and origin = mass centre: the box of the unrotated shape about its
// mass centre (what `grains props` reports).
Aabb aabb(const PolySuperellipsoid& shape, const Mat3& rotation = Mat3::Identity(),
          const Vec3& origin = Vec3::Zero());
// World box of a posed shape.
Aabb aabb(const PosedShape& posed);

struct BoundingRadiusOptions {
  double rel_tol = 1e-7;                       // target (upper - lower) / lower
  std::uint64_t max_evaluations = 400000;      // support calls; on exhaustion the bound is looser
};

struct BoundingRadius {
  double upper = 0;   // rigorous: >= max |x - c| over the surface
  double lower = 0;   // an actual surface distance (a point attaining it is `farthest`)
  Vec3 farthest = Vec3::Zero();  // surface point at distance `lower` from c, shape frame
  std::uint64_t evaluations = 0;
};

// Bounding radius about centre c (shape frame). Exact shortcuts for a sphere or an
// ellipsoid centred at c.
BoundingRadius bounding_radius_bounds(const PolySuperellipsoid& shape, const Vec3& centre,
                                      const BoundingRadiusOptions& options = {});
// The upper bound: the radius a broad phase may use without missing contacts.
double bounding_radius(const PolySuperellipsoid& shape, const Vec3& centre);

}  // namespace grains
