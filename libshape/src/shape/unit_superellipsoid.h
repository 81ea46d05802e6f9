// Internal: the unit superellipsoid (all radii 1) in the first octant, for the cube-map
// parameterisation shared by the surface-area quadrature and the mesh. A cube point q
// (components >= 0, largest = 1) maps to the surface point q / F(q)^(e2/2) (F is
// homogeneous of degree 2/e2), and the poly-superellipsoid point is that scaled by the
// octant's radii. Cube edges map to the edges of blocky shapes (e -> 0) and the cube's
// axis-plane lines to the ridges of sharp ones (e -> 2), so a grid on the cube puts points
// where curvature concentrates in both limits.
#pragma once

#include <algorithm>
#include <cmath>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::detail {

struct UnitSuperellipsoid {
  double e1, e2;

  // F at q >= 0 (componentwise) with max(q) = 1 (or any scale: the in-plane pair is
  // normalised by its larger member, so 2/e up to ~4e4 neither overflows nor underflows).
  double value(const Vec3& q) const {
    const double m = std::max(q.x(), q.y());
    double g = 0;
    if (m > 0) {
      const double s = std::pow(q.x() / m, 2.0 / e1) + std::pow(q.y() / m, 2.0 / e1);
      g = std::pow(m, 2.0 / e2) * std::pow(s, e1 / e2);
    }
    return g + std::pow(q.z(), 2.0 / e2);
  }

  // F and its gradient at q >= 0.
  double value_gradient(const Vec3& q, Vec3& grad) const {
    const double m = std::max(q.x(), q.y());
    double g = 0;
    grad.setZero();
    if (m > 0) {
      const double qx = q.x() / m, qy = q.y() / m;
      const double px = std::pow(qx, 2.0 / e1 - 1.0), py = std::pow(qy, 2.0 / e1 - 1.0);
      const double s = px * qx + py * qy;  // qx^(2/e1) + qy^(2/e1), in [1, 2]
      const double mp = std::pow(m, 2.0 / e2 - 1.0);
      const double sp = std::pow(s, e1 / e2 - 1.0);
      g = mp * m * sp * s;
      const double common = (2.0 / e2) * mp * sp;
      grad.x() = common * px;
      grad.y() = common * py;
    }
    double fz = 0;
    if (q.z() > 0) {
      const double pz = std::pow(q.z(), 2.0 / e2 - 1.0);
      fz = pz * q.z();
      grad.z() = (2.0 / e2) * pz;
    }
    return g + fz;
  }

  // Surface point of the unit shape on the ray through q (q >= 0, q != 0).
  Vec3 project(const Vec3& q) const { return q * std::pow(value(q), -0.5 * e2); }
};

// Poly-superellipsoid point for a cube point q of any signs: unit projection of |q|, then the
// octant's radii and the signs of q. Continuous across octants (a zero component stays 0).
inline Vec3 cube_map_point(const PolySuperellipsoid& shape, const Vec3& q) {
  const UnitSuperellipsoid unit{shape.e1(), shape.e2()};
  const Vec3 u = unit.project(q.cwiseAbs());
  const Vec3 r = shape.octant_radii(q);
  return {std::copysign(u.x() * r.x(), q.x()), std::copysign(u.y() * r.y(), q.y()),
          std::copysign(u.z() * r.z(), q.z())};
}

}  // namespace grains::detail
