// Helpers for the shape tests: random shapes (the paper's Fig. 7 ranges), random rotations,
// dense surface samples.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "grains/shape/poly_superellipsoid.h"
#include "grains/shape/random_rotation.h"
#include "grains/shape/surface.h"

namespace grains::test {

inline PolySuperellipsoid random_shape(std::mt19937_64& rng, double rlo = 0.01, double rhi = 5.0, double elo = 0.1,
                                       double ehi = 1.9) {
  std::uniform_real_distribution<double> ur(rlo, rhi), ue(elo, ehi);
  std::array<double, 6> r;
  for (auto& v : r) v = ur(rng);
  const double e1 = ue(rng), e2 = ue(rng);
  return PolySuperellipsoid(r, e1, e2);
}

inline Mat3 random_rotation(std::mt19937_64& rng) { return grains::random_rotation(rng).toRotationMatrix(); }

inline Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

// Dense surface samples: the cube map on a (2m)^2 grid per cube face, including every cube
// edge and axis-plane line (where blocky edges and sharp ridges are), plus the parametric
// (theta, phi) surface with power-spaced angles near each quadrant boundary.
inline std::vector<Vec3> dense_surface_samples(const PolySuperellipsoid& s, int m = 60) {
  std::vector<Vec3> pts;
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0})
      for (int i = 0; i <= 2 * m; ++i)
        for (int j = 0; j <= 2 * m; ++j) {
          Vec3 q;
          q[axis] = sign;
          q[(axis + 1) % 3] = -1.0 + i / static_cast<double>(m);
          q[(axis + 2) % 3] = -1.0 + j / static_cast<double>(m);
          pts.push_back(cube_map_point(s, q));
        }
  // Parametric angles clustered at 0 and pi/2 of each quadrant: u^3 spacing.
  std::vector<double> a;
  for (int i = 0; i <= m; ++i) {
    const double u = i / static_cast<double>(m);
    a.push_back(0.5 * M_PI * u * u * u);
    a.push_back(0.5 * M_PI * (1 - u * u * u));
  }
  for (int qt = 0; qt < 4; ++qt)
    for (double t : a)
      for (double p : a)
        for (double sp : {-1.0, 1.0}) pts.push_back(s.surface_point(qt * 0.5 * M_PI + t, sp * p));
  return pts;
}

}  // namespace grains::test
